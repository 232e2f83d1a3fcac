//! The `dh_robot!` procedural macro. A shell: all logic lives in `dh-codegen`. Users call it
//! through the `dh-dynamics` facade, whose `dh_robot!` passes the facade's own path.

use proc_macro::TokenStream;

#[doc(hidden)]
#[proc_macro]
pub fn dh_robot_impl(input: TokenStream) -> TokenStream {
    dh_codegen::expand::expand(input.into()).into()
}
