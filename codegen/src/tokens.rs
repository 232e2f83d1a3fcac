//! Small helpers for turning rendered text into tokens, shared by every emitter.

use proc_macro2::{Ident, TokenStream};
use quote::format_ident;

/// Rendered expression text as tokens.
pub(crate) fn parse(text: &str) -> TokenStream {
    text.parse().expect("emitted expressions are valid Rust")
}

/// A parameter the function does not read is named `_x`, so no warning reaches users.
pub(crate) fn parameter(name: &str, used: bool) -> Ident {
    if used {
        format_ident!("{name}")
    } else {
        format_ident!("_{name}")
    }
}
