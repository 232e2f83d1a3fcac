//! The f32 and batch variants of the Newton-Euler functions (`dh_robot!("robot.yaml", f32,
//! batch)`): the same rendered bodies as the f64 functions, emitted for another scalar type.
//! The f32 functions serve controllers with a single-precision FPU (they build `no_std`); the
//! batch functions evaluate `L` states per call on [`Lanes`](dh_core::Lanes), SIMD across
//! the states.

use crate::emit::{statements, Scalar};
use crate::generate::{parameter, parse};
use crate::record::Function;
use crate::render::Body;
use crate::twice::Twice;
use proc_macro2::{Literal, TokenStream};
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

/// Whether `function` has variants: the Newton-Euler functions without payload.
pub fn has_variants(function: Function) -> bool {
    matches!(
        function,
        Function::BaseWrench
            | Function::GravityWrench
            | Function::JointTorques
            | Function::BaseWrenchAndJointTorques
    )
}

/// `<function>_<suffix>` for `scalar`. `reuse_one_pass`: the base wrench is the one pass's
/// first part (as for f64). Wrenches are `[fx, fy, fz, mx, my, mz]` in {S}.
#[allow(clippy::too_many_arguments)]
pub fn emit_variant(
    function: Function,
    body: &Body,
    n: usize,
    krate: &TokenStream,
    scalar: Scalar,
    suffix: &str,
    reuse_one_pass: bool,
    type_name: &str,
    bodies: &mut Vec<TokenStream>,
) -> TokenStream {
    let p = quote! { #krate::__private };
    let ty = scalar.ty(&p);
    let n = Literal::usize_unsuffixed(n);
    let state = quote! { &[#ty; #n] };
    let name = format_ident!("{}_{suffix}", function.name());
    let generics = match scalar {
        Scalar::Lanes => quote! { <const L: #p::usize> },
        Scalar::F64 | Scalar::F32 => quote! {},
    };
    let used = if reuse_one_pass {
        [true; 5]
    } else {
        body.inputs_used
    };
    let (q, qd, qdd) = (
        parameter("q", used[0]),
        parameter("qd", used[1]),
        parameter("qdd", used[2]),
    );
    // A constant output is an f64 literal or constant: as a lane value it is splat.
    let outputs: Vec<TokenStream> = body
        .outputs
        .iter()
        .map(|o| {
            let o = parse(o);
            match scalar {
                Scalar::Lanes => quote! { #p::Lanes::<L>::from(#o) },
                Scalar::F64 | Scalar::F32 => o,
            }
        })
        .collect();
    let wrench = quote! { [#ty; 6] };
    let motion = quote! { #q: #state, #qd: #state, #qdd: #state };
    let (arguments, returns, value) = match function {
        Function::BaseWrench if reuse_one_pass => {
            let one_pass = format_ident!("base_wrench_and_joint_torques_{suffix}");
            (motion, wrench, quote! { Self::#one_pass(#q, #qd, #qdd).0 })
        }
        Function::BaseWrench => (motion, wrench, quote! { [#(#outputs),*] }),
        Function::GravityWrench => (quote! { #q: #state }, wrench, quote! { [#(#outputs),*] }),
        Function::JointTorques => (motion, quote! { [#ty; #n] }, quote! { [#(#outputs),*] }),
        _ => {
            let (w, torques) = outputs.split_at(6);
            (
                motion,
                quote! { (#wrench, [#ty; #n]) },
                quote! { ([#(#w),*], [#(#torques),*]) },
            )
        }
    };
    let body = if reuse_one_pass {
        value
    } else {
        let lets = statements(body, krate, scalar);
        match scalar {
            // Compiled in copies, each with its own `__F` (`Twice`).
            Scalar::Lanes => quote! { #lets #value },
            // One plain function, compiled for the build's target: products are not fused.
            Scalar::F32 | Scalar::F64 => quote! {
                #[allow(unused_imports)]
                use #p::unfused as __F;
                #lets #value
            },
        }
    };
    let plain = function.name();
    let doc = match scalar {
        Scalar::Lanes => format!(
            " `{plain}` for `L` states at once, lane k of every argument and result belonging \
             to state k (`Lanes::gather`, `Lanes::scatter`); each lane is bit for bit \
             `{plain}` of its state. Wrenches as `[fx, fy, fz, mx, my, mz]`."
        ),
        Scalar::F32 | Scalar::F64 => format!(
            " `{plain}` in single precision, for controllers with an f32 FPU: the same \
             operations in the same order as the f64 function's unfused (baseline) copy. \
             Wrenches as `[fx, fy, fz, mx, my, mz]`."
        ),
    };
    match scalar {
        Scalar::Lanes if !reuse_one_pass => {
            // One body, compiled twice: for the build's target (SSE2 on baseline x86-64) and
            // for AVX2, taken when the CPU has it (`dh_core::dispatch`).
            let state_plain = &state;
            let state = quote! { &'a [#ty; #n] };
            let (parameters, pass, pattern, types) = match function {
                Function::GravityWrench => (
                    quote! { q: #state_plain },
                    quote! { q },
                    quote! { #q },
                    quote! { #state },
                ),
                _ => (
                    quote! { q: #state_plain, qd: #state_plain, qdd: #state_plain },
                    quote! { q, qd, qdd },
                    quote! { #q, #qd, #qdd },
                    quote! { #state, #state, #state },
                ),
            };
            let (function, body) = Twice {
                p: &p,
                type_name,
                function: &format!("{}_{suffix}", function.name()),
                signature: quote! {
                    #[doc = #doc]
                    #[inline]
                    #[must_use]
                    pub fn #name #generics(#parameters) -> #returns
                },
                pass,
                pattern,
                types,
                returns,
                lanes: true,
                body,
            }
            .emit();
            bodies.push(body);
            function
        }
        _ => quote! {
            #[doc = #doc]
            #[inline]
            #[must_use]
            pub fn #name #generics(#arguments) -> #returns {
                #body
            }
        },
    }
}
