//! The macro's whole job, as a function: parse the call, find and read the robot file, report
//! every problem as a compile error on the path literal, or generate the code.

use crate::generate::{generate, Source};
use dh_model::parse_robot;
use proc_macro2::{Delimiter, TokenStream, TokenTree};
use std::path::{Path, PathBuf};

/// Checked first, then `CARGO_MANIFEST_DIR`: lets trybuild (which builds test cases in its
/// own folder) point the macro at the real crate.
pub const MANIFEST_DIR_OVERRIDE: &str = "CARGO_MANIFEST_DIR_OVERRIDE";

/// Expands `[krate] "path/to/robot.yaml"` (what the facade's `dh_robot!` forwards).
pub fn expand(input: TokenStream) -> TokenStream {
    let (krate, literal) = match split_input(input) {
        Ok(parts) => parts,
        Err(error) => return error.to_compile_error(),
    };
    let relative = literal.value();
    let span = literal.span();
    let error = |message: String| syn::Error::new(span, message).to_compile_error();
    if Path::new(&relative).is_absolute() || relative.starts_with('/') || relative.starts_with('\\')
    {
        return error(format!(
            "`{relative}` is an absolute path; write the robot file's path relative to the crate's Cargo.toml"
        ));
    }
    let Some(manifest_dir) = manifest_dir() else {
        return error("CARGO_MANIFEST_DIR is not set: dh_robot! must be expanded by cargo".into());
    };
    let full = manifest_dir.join(&relative);
    let text = match std::fs::read_to_string(&full) {
        Ok(text) => text,
        Err(e) => {
            return error(format!(
                "cannot read robot file `{relative}` (paths are relative to the crate's Cargo.toml): {}",
                describe_io_error(&e)
            ))
        }
    };
    let full_text = full.to_string_lossy().into_owned();
    match parse_robot(&relative, &text) {
        Ok(robot) => generate(
            &robot,
            &Source {
                display_path: &relative,
                track: Some(&full_text),
            },
            &krate,
        ),
        Err(file_error) => {
            let mut errors = file_error
                .lines()
                .into_iter()
                .map(|line| syn::Error::new(span, line));
            let mut combined = errors
                .next()
                .expect("a file error has at least one problem");
            combined.extend(errors);
            let compile_errors = combined.to_compile_error();
            // Still depend on the file, so editing it re-runs the macro.
            quote::quote! {
                #compile_errors
                const _: &[u8] = #krate::__private::include_bytes!(#full_text);
            }
        }
    }
}

fn describe_io_error(e: &std::io::Error) -> String {
    match e.kind() {
        std::io::ErrorKind::NotFound => "no such file".into(),
        std::io::ErrorKind::InvalidData => "the file is not UTF-8 text".into(),
        _ => e.to_string(),
    }
}

fn manifest_dir() -> Option<PathBuf> {
    std::env::var_os(MANIFEST_DIR_OVERRIDE)
        .or_else(|| std::env::var_os("CARGO_MANIFEST_DIR"))
        .map(PathBuf::from)
}

/// `[krate] "path"` with an optional trailing comma.
fn split_input(input: TokenStream) -> syn::Result<(TokenStream, syn::LitStr)> {
    let mut tokens = input.into_iter().peekable();
    let krate = match tokens.next() {
        Some(TokenTree::Group(g)) if g.delimiter() == Delimiter::Bracket => g.stream(),
        _ => {
            return Err(syn::Error::new(
                proc_macro2::Span::call_site(),
                "call this macro as `dh_dynamics::dh_robot!(\"robots/my_robot.yaml\")`",
            ))
        }
    };
    let rest: TokenStream = tokens.collect();
    let parser = |stream: syn::parse::ParseStream| -> syn::Result<syn::LitStr> {
        let literal: syn::LitStr = stream.parse().map_err(|e| {
            syn::Error::new(
                e.span(),
                "expected the robot file's path as a string literal, as in `dh_robot!(\"robots/my_robot.yaml\")`",
            )
        })?;
        if stream.peek(syn::Token![,]) {
            stream.parse::<syn::Token![,]>()?;
        }
        if !stream.is_empty() {
            return Err(stream.error("unexpected input after the robot file's path"));
        }
        Ok(literal)
    };
    let literal = syn::parse::Parser::parse2(parser, rest)?;
    Ok((krate, literal))
}
