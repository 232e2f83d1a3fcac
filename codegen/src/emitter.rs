//! What every generated item needs to know of the robot and the call ([`Emitter`]), and the
//! parts of a function that follow from its row of the API table alone: its arguments, its
//! result type and how the result is built from a body's rendered outputs. Real functions,
//! their variants, the trait impl and the stub for a file with errors are all made of these.

use crate::api::{Function, Output};
use crate::emit::Scalar;
use crate::tokens::parameter;
use dh_model::JointKind;
use dh_model::Robot;
use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote, ToTokens};

/// The context of one expansion.
pub(crate) struct Emitter<'a> {
    /// The facade crate's path, and its `__private` module's.
    pub krate: &'a TokenStream,
    pub p: TokenStream,
    /// The joint count as written in types: a literal, or `N` in a stub that has none.
    pub n: TokenStream,
    pub type_name: &'a str,
    /// The robot; `None` in a stub.
    pub robot: Option<&'a Robot>,
    /// Items beside the robot's type: the bodies compiled in copies.
    pub bodies: Vec<TokenStream>,
}

/// The index in a body's `inputs_used` of an input.
fn input_index(input: &str) -> usize {
    match input {
        "q" => 0,
        "qd" => 1,
        "qdd" => 2,
        "payload" => 3,
        "tau" => 4,
        _ => unreachable!("the API table's inputs are q, qd, qdd and tau"),
    }
}

impl<'a> Emitter<'a> {
    pub fn new(krate: &'a TokenStream, type_name: &'a str, dof: Option<usize>) -> Self {
        let n = match dof {
            Some(n) => Literal::usize_unsuffixed(n).into_token_stream(),
            None => quote! { N },
        };
        Emitter {
            krate,
            p: quote! { #krate::__private },
            n,
            type_name,
            robot: None,
            bodies: Vec::new(),
        }
    }

    /// A joint vector of `scalar` (without the reference).
    pub fn joint_vector(&self, scalar: Scalar) -> TokenStream {
        let (ty, n) = (scalar.ty(&self.p), &self.n);
        quote! { [#ty; #n] }
    }

    /// The arguments of `function`: each input's name (`_`-prefixed where `used` says it is not
    /// read) and type without the reference, the payload last where there is one.
    pub fn arguments(
        &self,
        function: Function,
        scalar: Scalar,
        used: impl Fn(usize) -> bool,
    ) -> Vec<(Ident, TokenStream)> {
        let p = &self.p;
        let mut arguments: Vec<(Ident, TokenStream)> = (function.row.inputs.iter())
            .map(|&input| {
                let name = parameter(input, used(input_index(input)));
                (name, self.joint_vector(scalar))
            })
            .collect();
        if function.with_payload() {
            let name = parameter("payload", used(input_index("payload")));
            arguments.push((name, quote! { #p::Payload }));
        }
        arguments
    }

    /// The result type of `function` for `scalar`: the trait's types for f64, arrays for the
    /// variants (wrenches as `[fx, fy, fz, mx, my, mz]`, momenta as `[px, py, pz, lx, ly, lz]`).
    pub fn output_type(&self, output: Output, scalar: Scalar) -> TokenStream {
        let (p, n) = (&self.p, &self.n);
        let ty = scalar.ty(p);
        match (output, scalar) {
            (Output::Wrench, Scalar::F64) => quote! { #p::Wrench },
            (Output::Wrench, _) => quote! { [#ty; 6] },
            (Output::Momentum, Scalar::F64) => quote! { #p::Momentum },
            (Output::Momentum, _) => quote! { [#ty; 6] },
            (Output::JointVector(_), _) => quote! { [#ty; #n] },
            (Output::WrenchAndTorques, Scalar::F64) => quote! { (#p::Wrench, [#ty; #n]) },
            (Output::WrenchAndTorques, _) => quote! { ([#ty; 6], [#ty; #n]) },
            (Output::JointMatrix(_), _) => quote! { [[#ty; #n]; #n] },
            (Output::PayloadRegressor, _) => quote! { #p::PayloadRegressor },
            (Output::Capsules, _) => quote! { [#p::Option<#p::Capsule>; #n] },
            (Output::JointAxes, _) => quote! { [#p::JointAxis; #n] },
            (Output::Poses, _) => quote! { [#p::Pose; #n] },
            (Output::Pose, _) => quote! { #p::Pose },
            (Output::Jacobian, _) => quote! { [[#ty; #n]; 6] },
            (Output::LinearAngular, _) => quote! { [#ty; 6] },
        }
    }

    /// The result built from a body's outputs, in the order of the row's shape.
    pub fn value(&self, output: Output, outputs: &[TokenStream], scalar: Scalar) -> TokenStream {
        let p = &self.p;
        let wrench = |o: &[TokenStream]| {
            let (f, m) = o.split_at(3);
            match scalar {
                Scalar::F64 => quote! { #p::Wrench::from_arrays([#(#f),*], [#(#m),*]) },
                Scalar::F32 | Scalar::Lanes => quote! { [#(#o),*] },
            }
        };
        let robot = || self.robot.expect("only a robot's functions have values");
        match output {
            Output::Wrench => wrench(outputs),
            Output::Momentum => match scalar {
                Scalar::F64 => {
                    let (linear, angular) = outputs.split_at(3);
                    quote! { #p::Momentum::from_arrays([#(#linear),*], [#(#angular),*]) }
                }
                Scalar::F32 | Scalar::Lanes => quote! { [#(#outputs),*] },
            },
            Output::JointVector(_) => quote! { [#(#outputs),*] },
            Output::WrenchAndTorques => {
                let (w, torques) = outputs.split_at(6);
                let w = wrench(w);
                quote! { (#w, [#(#torques),*]) }
            }
            Output::JointMatrix(_) => {
                let n = robot().dof();
                let rows = outputs
                    .chunks(outputs.len() / n.max(1))
                    .map(|row| quote! { [#(#row),*] });
                quote! { [#(#rows),*] }
            }
            Output::PayloadRegressor => {
                // Column-major storage: ten columns of six rows.
                let columns = (0..10).map(|k| {
                    let column = (0..6).map(|r| &outputs[r * 10 + k]);
                    quote! { [#(#column),*] }
                });
                quote! { #p::PayloadRegressor::from_array_storage(#p::ArrayStorage([#(#columns),*])) }
            }
            Output::Capsules => {
                let mut next = outputs.chunks(6);
                let entries = robot()
                    .joints
                    .iter()
                    .map(|joint| match &joint.link.capsule {
                        Some(capsule) => {
                            let v = next.next().expect("six values for each capsule");
                            let (from, to) = v.split_at(3);
                            let radius = Literal::f64_unsuffixed(capsule.radius);
                            quote! { #p::Some(#p::Capsule::new([#(#from),*], [#(#to),*], #radius)) }
                        }
                        None => quote! { #p::None },
                    });
                quote! { [#(#entries),*] }
            }
            Output::JointAxes => {
                let entries = robot()
                    .joints
                    .iter()
                    .zip(outputs.chunks(6))
                    .map(|(joint, v)| {
                        let (point, direction) = v.split_at(3);
                        let revolute = joint.kind == JointKind::Revolute;
                        quote! { #p::JointAxis::new([#(#point),*], [#(#direction),*], #revolute) }
                    });
                quote! { [#(#entries),*] }
            }
            Output::Poses => {
                let poses = outputs.chunks(12).map(|v| pose(p, v));
                quote! { [#(#poses),*] }
            }
            Output::Pose => pose(p, outputs),
            Output::Jacobian => {
                let rows = outputs
                    .chunks(outputs.len() / 6)
                    .map(|row| quote! { [#(#row),*] });
                quote! { [#(#rows),*] }
            }
            Output::LinearAngular => quote! { [#(#outputs),*] },
        }
    }

    /// The method of the trait impl for `function`: `body`, or forwarding to the inherent
    /// function.
    pub fn trait_method(&self, function: Function, body: Option<TokenStream>) -> TokenStream {
        let name = format_ident!("{}", function.name());
        let arguments = self.arguments(function, Scalar::F64, |_| body.is_none());
        let names = arguments.iter().map(|(name, _)| name);
        let declared = arguments.iter().map(|(name, ty)| quote! { #name: &#ty });
        let returns = self.output_type(function.row.output, Scalar::F64);
        match body {
            Some(body) => quote! {
                fn #name(&self, #(#declared),*) -> #returns { #body }
            },
            None => quote! {
                #[inline]
                fn #name(&self, #(#declared),*) -> #returns {
                    Self::#name(#(#names),*)
                }
            },
        }
    }
}

/// A pose from its twelve values: `[R | o]` row by row.
fn pose(p: &TokenStream, v: &[TokenStream]) -> TokenStream {
    let rows = v.chunks(4).map(|row| {
        let rotation = &row[..3];
        quote! { [#(#rotation),*] }
    });
    let origin = v.chunks(4).map(|row| &row[3]);
    quote! { #p::Pose::from_arrays([#(#rows),*], [#(#origin),*]) }
}
