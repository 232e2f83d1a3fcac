//! The `dh_robot!` procedural macro: the compile-time stage of the pipeline
//! (`docs/architecture.md`), where a robot file becomes code. A shell: all logic lives in
//! `dh-codegen` (ordinary library code, testable without a macro). Users call it through the
//! `dh-dynamics` facade, whose `dh_robot!` passes the facade's own path, so that generated code
//! reaches everything through `$crate::__private`.

use proc_macro::TokenStream;

#[doc(hidden)]
#[proc_macro]
pub fn dh_robot_impl(input: TokenStream) -> TokenStream {
    dh_codegen::expand::expand(input.into()).into()
}
