//! A generated function whose body is compiled in several versions, one per instruction set,
//! and chosen at run time by what the CPU has (function multiversioning, `dh_core::dispatch`):
//! the build's target, AVX2 with fused multiply-adds, and for batches of eight lanes or more
//! AVX-512. The body is generic over the version's `Fusion` (`__F`), the public function hands
//! its arguments to `fastest` with the body's type, and the body is a hidden unit type
//! implementing `Compiled` next to the robot's type.

use proc_macro2::{Ident, TokenStream};
use quote::{format_ident, quote};

/// The parts of one such function.
pub(crate) struct Multiversion<'a> {
    /// `__private`'s path.
    pub p: &'a TokenStream,
    /// The robot's type and the function's name (with its variant's suffix): the body's type
    /// is named after both.
    pub type_name: &'a str,
    pub function: &'a str,
    /// Attributes and `pub fn name<..>(..) -> R` of the public function.
    pub signature: TokenStream,
    /// The public function's argument names, in order, and the body's bindings of them (the
    /// same names, `_`-prefixed where the body does not read them).
    pub pass: TokenStream,
    pub pattern: TokenStream,
    /// The arguments' types, with the lifetime `'a`, and the result's.
    pub types: TokenStream,
    pub returns: TokenStream,
    /// Whether the function is generic over the lane count `L` (batches).
    pub lanes: bool,
    pub body: TokenStream,
}

impl Multiversion<'_> {
    /// The public function (an item of the robot's `impl`) and the body (a module item).
    pub fn emit(self) -> (TokenStream, TokenStream) {
        let Multiversion {
            p,
            pass,
            pattern,
            types,
            returns,
            body,
            signature,
            ..
        } = &self;
        let body_type = self.body_type();
        // Batches are generic over the lane count and choose among three copies.
        let (declare, apply, impl_generics, dispatch) = match self.lanes {
            true => (
                quote! { <const L: #p::usize> },
                quote! { <L> },
                quote! { <'a, const L: #p::usize> },
                quote! { #p::fastest_lanes::<#body_type<L>, _, L> },
            ),
            false => (
                quote! {},
                quote! {},
                quote! { <'a> },
                quote! { #p::fastest::<#body_type, _> },
            ),
        };
        let function = quote! {
            #signature {
                #dispatch((#pass,))
            }
        };
        let body = quote! {
            #[doc(hidden)]
            struct #body_type #declare;
            #[allow(clippy::all, clippy::pedantic, clippy::nursery, unused_parens)]
            impl #impl_generics #p::Compiled<(#types,)> for #body_type #apply {
                type Output = #returns;
                #[inline(always)]
                fn run<__F: #p::Fusion>((#pattern,): (#types,)) -> #returns {
                    #body
                }
            }
        };
        (function, body)
    }

    /// `__<Type><Function>`, the function's name in UpperCamelCase.
    fn body_type(&self) -> Ident {
        let camel: String = self
            .function
            .split('_')
            .map(|word| {
                let mut chars = word.chars();
                chars.next().map_or(String::new(), |first| {
                    first.to_ascii_uppercase().to_string() + chars.as_str()
                })
            })
            .collect();
        format_ident!("__{}{camel}", self.type_name)
    }
}
