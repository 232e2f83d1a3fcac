//! The f32 and batch variants of the Newton-Euler functions (`dh_robot!("robot.yaml", f32,
//! batch)`): the same rendered bodies as the f64 functions, emitted for another scalar type.
//! The f32 functions serve controllers with a single-precision FPU (they build `no_std`); the
//! batch functions evaluate `L` states per call on [`Lanes`](dh_core::Lanes), SIMD across
//! the states. Which functions have them is the API table's `variants` column.

use crate::api::{Function, Output};
use crate::emit::{statements, Scalar};
use crate::emitter::Emitter;
use crate::multiversion::Multiversion;
use crate::render::Body;
use crate::tokens::parse;
use proc_macro2::{Ident, TokenStream};
use quote::{format_ident, quote};

/// Which variants a `dh_robot!` call asks for, after the path.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Variants {
    /// `f32`: `<function>_f32` on `f32` states.
    pub f32: bool,
    /// `batch`: `<function>_batch::<L>` on `Lanes<L>` states.
    pub batch: bool,
}

impl Variants {
    /// The options a call may name, for error messages.
    pub const NAMES: &'static str = "`f32`, `batch`";

    /// Sets the option `name`; `false` if there is no such option.
    pub fn set(&mut self, name: &str) -> bool {
        match name {
            "f32" => self.f32 = true,
            "batch" => self.batch = true,
            _ => return false,
        }
        true
    }

    /// The scalar types asked for, each with its function-name suffix.
    pub fn scalars(self) -> impl Iterator<Item = (Scalar, &'static str)> {
        [
            (self.f32, Scalar::F32, "f32"),
            (self.batch, Scalar::Lanes, "batch"),
        ]
        .into_iter()
        .filter(|(wanted, ..)| *wanted)
        .map(|(_, scalar, suffix)| (scalar, suffix))
    }
}

/// Whether `function` has variants: its row says so, and it is not a payload variant.
pub fn has_variants(function: Function) -> bool {
    function.row.variants && !function.with_payload()
}

/// The name and generics of a variant.
pub(crate) fn variant_name(
    e: &Emitter,
    function: Function,
    scalar: Scalar,
    suffix: &str,
    stub_generics: bool,
) -> (Ident, TokenStream) {
    let p = &e.p;
    let lanes = match scalar {
        Scalar::Lanes => quote! { const L: #p::usize },
        Scalar::F64 | Scalar::F32 => quote! {},
    };
    let generics = match (stub_generics, scalar) {
        // A stub without a joint count is generic over it.
        (true, _) => quote! { <const N: #p::usize, #lanes> },
        (false, Scalar::Lanes) => quote! { <#lanes> },
        (false, _) => quote! {},
    };
    (format_ident!("{}_{suffix}", function.name()), generics)
}

/// `<function>_<suffix>` for `scalar`. `part_of`: the function whose result starts with this
/// one's, which this one calls (as for f64).
pub(crate) fn emit_variant(
    e: &mut Emitter,
    function: Function,
    body: &Body,
    (scalar, suffix): (Scalar, &str),
    part_of: Option<Function>,
) -> TokenStream {
    let p = e.p.clone();
    let (name, generics) = variant_name(e, function, scalar, suffix, false);
    let used = |k: usize| part_of.is_some() || body.inputs_used[k];
    let arguments = e.arguments(function, scalar, used);
    let names: Vec<&Ident> = arguments.iter().map(|(name, _)| name).collect();
    let declared = arguments.iter().map(|(name, ty)| quote! { #name: &#ty });
    let returns = e.output_type(function.row.output, scalar);
    // A constant output is an f64 literal or constant: as a lane value it is splat.
    let outputs: Vec<TokenStream> = (body.outputs.iter())
        .map(|o| {
            let o = parse(o);
            match scalar {
                Scalar::Lanes => quote! { #p::Lanes::<L>::from(#o) },
                Scalar::F64 | Scalar::F32 => o,
            }
        })
        .collect();
    let value = match part_of {
        Some(whole) => {
            let whole = format_ident!("{}_{suffix}", whole.name());
            quote! { Self::#whole(#(#names),*).0 }
        }
        None => e.value(function.row.output, &outputs, scalar),
    };
    let body = match (part_of, scalar) {
        (Some(_), _) => value,
        // Compiled in copies, each with its own `__F` (`Multiversion`).
        (None, Scalar::Lanes) => {
            let lets = statements(body, e.krate, scalar);
            quote! { #lets #value }
        }
        // One plain function, compiled for the build's target: products are not fused.
        (None, Scalar::F32 | Scalar::F64) => {
            let lets = statements(body, e.krate, scalar);
            quote! {
                #[allow(unused_imports)]
                use #p::unfused as __F;
                #lets #value
            }
        }
    };
    let plain = function.name();
    let layout = match function.row.output {
        Output::Momentum => "Momenta as `[px, py, pz, lx, ly, lz]`.",
        _ => "Wrenches as `[fx, fy, fz, mx, my, mz]`.",
    };
    let doc = match scalar {
        Scalar::Lanes => format!(
            " `{plain}` for `L` states at once, lane k of every argument and result belonging \
             to state k (`Lanes::gather`, `Lanes::scatter`); each lane is bit for bit \
             `{plain}` of its state. {layout}"
        ),
        Scalar::F32 | Scalar::F64 => format!(
            " `{plain}` in single precision, for controllers with an f32 FPU: the same \
             operations in the same order as the f64 function's unfused (baseline) copy. \
             {layout}"
        ),
    };
    if scalar != Scalar::Lanes || part_of.is_some() {
        return quote! {
            #[doc = #doc]
            #[inline]
            #[must_use]
            pub fn #name #generics(#(#declared),*) -> #returns {
                #body
            }
        };
    }
    // One body, compiled in copies: for the build's target (SSE2 on baseline x86-64), for
    // AVX2 and, for eight lanes or more, AVX-512, taken when the CPU has it
    // (`dh_core::dispatch`). The public function's parameters keep their names; the body's
    // bindings are `_`-prefixed where it does not read them.
    let plain_names: Vec<Ident> = (function.row.inputs.iter())
        .map(|input| format_ident!("{input}"))
        .collect();
    let types: Vec<&TokenStream> = arguments.iter().map(|(_, ty)| ty).collect();
    let (function, body) = Multiversion {
        p: &p,
        type_name: e.type_name,
        function: &name.to_string(),
        signature: quote! {
            #[doc = #doc]
            #[inline]
            #[must_use]
            pub fn #name #generics(#(#plain_names: &#types),*) -> #returns
        },
        pass: quote! { #(#plain_names),* },
        pattern: quote! { #(#names),* },
        types: quote! { #(&'a #types),* },
        returns,
        lanes: true,
        body,
    }
    .emit();
    e.bodies.push(body);
    function
}
