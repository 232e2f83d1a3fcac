//! The type a robot file that failed validation names, with every function of the API table,
//! its variants and the trait, bodies that never run (the expansion carries the file's errors,
//! so nothing is built): code that uses the type then reports only the file's errors. The
//! signatures come from the same [`Emitter`] as a robot's, so the two cannot drift.

use crate::api::Function;
use crate::emit::Scalar;
use crate::emitter::Emitter;
use crate::variants::{has_variants, variant_name, Variants};
use proc_macro2::TokenStream;
use quote::{format_ident, quote};

/// The stub of `type_name`. Without a joint count the functions are generic over it.
pub fn stub(
    type_name: &str,
    dof: Option<usize>,
    variants: Variants,
    krate: &TokenStream,
    span: proc_macro2::Span,
) -> TokenStream {
    let e = Emitter::new(krate, type_name, dof);
    let (p, n) = (&e.p, &e.n);
    let type_name = proc_macro2::Ident::new(type_name, span);
    let generics = match dof {
        Some(_) => quote! {},
        None => quote! { <const N: #p::usize> },
    };
    let never = quote! { #p::unreachable!("the robot file has errors") };
    let signature = |function: Function, scalar: Scalar| {
        let arguments = e.arguments(function, scalar, |_| false);
        let declared = arguments.iter().map(|(name, ty)| quote! { #name: &#ty });
        let returns = e.output_type(function.row.output, scalar);
        (quote! { #(#declared),* }, returns)
    };
    let mut inherent = Vec::new();
    for function in Function::all() {
        let name = format_ident!("{}", function.name());
        let (arguments, returns) = signature(function, Scalar::F64);
        inherent.push(quote! { pub fn #name #generics(#arguments) -> #returns { #never } });
    }
    for function in Function::all().filter(|&f| has_variants(f)) {
        for (scalar, suffix) in variants.scalars() {
            let (name, generics) = variant_name(&e, function, scalar, suffix, dof.is_none());
            let (arguments, returns) = signature(function, scalar);
            inherent.push(quote! { pub fn #name #generics(#arguments) -> #returns { #never } });
        }
    }
    let constants = dof.map(|_| {
        quote! {
            pub const DOF: #p::usize = #n;
            pub const NAME: &'static #p::str = "";
            pub const JOINT_NAMES: [&'static #p::str; #n] = [""; #n];
            pub const TOTAL_MASS: #p::f64 = 0.0;
        }
    });
    let trait_impl = dof.map(|_| {
        let methods = Function::all().map(|function| e.trait_method(function, Some(never.clone())));
        quote! {
            impl #p::RobotDynamics<#n> for #type_name {
                fn name(&self) -> &#p::str { #never }
                fn joint_names(&self) -> [&#p::str; #n] { #never }
                fn total_mass(&self) -> #p::f64 { #never }
                #(#methods)*
            }
        }
    });
    quote! {
        #[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
        pub struct #type_name;
        #[allow(unused, clippy::all)]
        impl #type_name {
            #constants
            #(#inherent)*
        }
        #trait_impl
    }
}
