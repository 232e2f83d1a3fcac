//! A generated f64 function from its row and its rendered body: the doc comment with the
//! operation count, the signature, and the body, compiled in copies (`multiversion`) except
//! for kinematics and for a function that is a part of another one's result.

use crate::api::{Function, Kind};
use crate::emit::{statements, Scalar};
use crate::emitter::Emitter;
use crate::multiversion::Multiversion;
use crate::record::OpCount;
use crate::render::Body;
use crate::tokens::parse;
use proc_macro2::TokenStream;
use quote::{format_ident, quote};

/// What a payload variant's doc says after the plain function's name.
const WITH_PAYLOAD: &str = " with `payload` fixed to the last link (its ten parameters are \
                            inputs of the same recursion, not a second pass)";

/// A function's doc comment, from its row's.
pub(crate) fn doc(function: Function) -> String {
    let doc = function.row.doc;
    match function.with_payload() {
        true => {
            let plain = doc.split_once(". ").map_or(doc, |(first, _)| first);
            format!(" `{}`{WITH_PAYLOAD}: {plain}.", function.row.name)
        }
        false => format!(" {doc}."),
    }
}

/// The f64 function for the robot's `impl`. `part_of`: a function whose result starts with
/// this one's and which costs the same, so this one calls it (the base wrench is the one
/// pass's first part: the wrench needs every link's force anyway).
pub(crate) fn emit_function(
    e: &mut Emitter,
    function: Function,
    body: &Body,
    counts: &OpCount,
    part_of: Option<Function>,
) -> TokenStream {
    let p = &e.p;
    let used = |k: usize| part_of.is_some() || body.inputs_used[k];
    let arguments = e.arguments(function, Scalar::F64, used);
    let names: Vec<_> = arguments.iter().map(|(name, _)| name.clone()).collect();
    let types: Vec<_> = arguments.iter().map(|(_, ty)| ty.clone()).collect();
    let returns = e.output_type(function.row.output, Scalar::F64);
    let (doc, cost) = (doc(function), format!(" Cost: {counts}."));
    let name = format_ident!("{}", function.name());
    let signature = quote! {
        #[doc = #doc]
        ///
        #[doc = #cost]
        #[inline]
        #[must_use]
        pub fn #name(#(#names: &#types),*) -> #returns
    };
    if let Some(whole) = part_of {
        let whole = format_ident!("{}", whole.name());
        return quote! { #signature { Self::#whole(#(#names),*).0 } };
    }
    let lets = statements(body, e.krate, Scalar::F64);
    let outputs: Vec<TokenStream> = body.outputs.iter().map(|o| parse(o)).collect();
    let value = e.value(function.row.output, &outputs, Scalar::F64);
    if function.row.kind == Kind::Kinematics {
        return quote! { #signature { #lets #value } };
    }
    // The payload's ten parameters, made once when the payload was: `pl[k]` in the body.
    let read_payload = (function.with_payload() && body.inputs_used[3]).then(|| {
        let payload = names.last().expect("the payload is the last argument");
        quote! { let pl = #p::Payload::parameters(#payload); }
    });
    // One body, compiled in copies: for the build's target (SSE2 on baseline x86-64) and for
    // AVX2 with FMA, taken when the CPU has it (`dh_core::dispatch`).
    let (function, body) = Multiversion {
        p,
        type_name: e.type_name,
        function: function.name(),
        signature,
        pass: quote! { #(#names),* },
        pattern: quote! { #(#names),* },
        types: quote! { #(&'a #types),* },
        returns,
        lanes: false,
        body: quote! { #read_payload #lets #value },
    }
    .emit();
    e.bodies.push(body);
    function
}
