//! The macro's whole job, as a function: parse the call, find and read the robot file, report
//! every problem as a compile error on the path literal, or generate the code.
//!
//! Where the file is looked for, in order:
//! 1. relative to the calling crate's manifest directory (`CARGO_MANIFEST_DIR`);
//! 2. for a bare file name (no directory) found nowhere there, among the robot files bundled
//!    with `dh-dynamics` (its `robots/` folder, shipped in the published package).

use crate::generate::{generate, Source};
use crate::stub::stub;
use crate::variants::Variants;
use dh_model::urdf::UrdfOptions;
use dh_model::{declared_type, load_robot, read_text, RobotFile, MAX_FILE_BYTES};
use proc_macro2::{Delimiter, Span, TokenStream, TokenTree};
use std::path::{Path, PathBuf};

/// Checked first, then `CARGO_MANIFEST_DIR`: lets this project's compile-error tests
/// (trybuild builds them in its own folder) point the macro at the real crate. Named after the
/// project so that no user build sets it by accident; documented in `docs/robot-file.md`.
pub const MANIFEST_DIR_OVERRIDE: &str = "DH_DYNAMICS_TEST_MANIFEST_DIR";

/// Where the robot files bundled with `dh-dynamics` can be, seen from this crate's own
/// source: beside it in a checkout or a path dependency (the facade is the parent folder),
/// in a registry (`dh-dynamics-<version>` is a sibling) or vendored (`dh-dynamics`).
fn bundled_dirs() -> Vec<PathBuf> {
    let here = Path::new(env!("CARGO_MANIFEST_DIR"));
    let Some(parent) = here.parent() else {
        return Vec::new();
    };
    vec![
        parent.join("robots"),
        parent
            .join(concat!("dh-dynamics-", env!("CARGO_PKG_VERSION")))
            .join("robots"),
        parent.join("dh-dynamics").join("robots"),
    ]
}

/// The first bundled folder that exists, with its robot files' names.
fn bundled() -> Option<(PathBuf, Vec<String>)> {
    bundled_dirs().into_iter().find_map(|dir| {
        let mut names: Vec<String> = std::fs::read_dir(&dir)
            .ok()?
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".yaml"))
            .collect();
        names.sort();
        Some((dir, names))
    })
}

/// The file the macro reads, and how to describe it in the doc comment.
struct Found {
    path: PathBuf,
    origin: String,
}

/// Looks the robot file up; the error lists every place looked at.
fn resolve(relative: &str, manifest_dir: &Path) -> Result<Found, String> {
    let local = manifest_dir.join(relative);
    // Anything there is taken: the reader refuses what is no regular file, saying so.
    if local.exists() {
        return Ok(Found {
            origin: format!("`{relative}` of the calling crate"),
            path: local,
        });
    }
    let bare = !relative.contains(['/', '\\']);
    let mut looked = vec![local.display().to_string()];
    if bare {
        if let Some((dir, names)) = bundled() {
            let path = dir.join(relative);
            if path.exists() {
                return Ok(Found {
                    origin: format!("`{relative}` bundled with dh-dynamics"),
                    path,
                });
            }
            looked.push(path.display().to_string());
            return Err(format!(
                "no robot file `{relative}`: looked at {}; the robot files bundled with dh-dynamics are {}",
                looked.join(" and "),
                names.join(", ")
            ));
        }
        looked.extend(
            bundled_dirs()
                .iter()
                .map(|d| d.join(relative).display().to_string()),
        );
    }
    Err(format!(
        "no robot file `{relative}`: looked at {} (paths are relative to the crate's Cargo.toml{}){}",
        looked.join(", "),
        if bare {
            "; bare names are also looked up among the robot files bundled with dh-dynamics"
        } else {
            ""
        },
        bundled_hint(relative)
    ))
}

/// For a path whose file name is one of the bundled robot files (`robots/kuka_kr1000.yaml`
/// in a crate that has no such folder): how to name the bundled one.
fn bundled_hint(relative: &str) -> String {
    let name = relative.rsplit(['/', '\\']).next().unwrap_or(relative);
    match bundled() {
        Some((_, names)) if names.iter().any(|n| n == name) => format!(
            "; `{name}` is bundled with dh-dynamics: write `dh_robot!(\"{name}\")` to use it"
        ),
        _ => String::new(),
    }
}

/// Expands `[krate] "path/to/robot.yaml"` (what the facade's `dh_robot!` forwards).
pub fn expand(input: TokenStream) -> TokenStream {
    let (krate, literal, variants) = match split_input(input) {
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
    let found = match resolve(&relative, &manifest_dir) {
        Ok(found) => found,
        Err(message) => return error(message),
    };
    match load_robot(&relative, &found.path, &UrdfOptions::default()) {
        Ok(loaded) => {
            let track: Vec<String> = loaded
                .files
                .iter()
                .map(|f| f.to_string_lossy().into_owned())
                .collect();
            generate(
                &loaded.robot,
                &Source {
                    display_path: &relative,
                    origin: &found.origin,
                    track: &track,
                },
                variants,
                &krate,
            )
        }
        Err(file_error) => {
            let mut errors = file_error
                .lines()
                .into_iter()
                .map(|line| syn::Error::new(span, line));
            let Some(mut combined) = errors.next() else {
                return error(format!("{relative}: the file does not describe a robot"));
            };
            combined.extend(errors);
            let compile_errors = combined.to_compile_error();
            // The type the file names, with bodies that never run, so that code using it
            // reports nothing but the file's errors.
            let text = read_text(&found.path, MAX_FILE_BYTES as u64).unwrap_or_default();
            let stub = declared_type(&text)
                .map(|(type_name, dof)| stub(&type_name, dof, variants, &krate, Span::call_site()));
            // Still depend on the files, so editing them re-runs the macro.
            let tracked = tracked_files(&found.path, &text)
                .into_iter()
                .map(|path| path.to_string_lossy().into_owned());
            quote::quote! {
                #compile_errors
                #stub
                #(const _: &[u8] = #krate::__private::include_bytes!(#tracked);)*
            }
        }
    }
}

/// The file, and the URDF a robot file refers to if it names one that exists (so that
/// fixing either re-runs the macro). Only regular files: `include_bytes!` of a device or a
/// FIFO would never finish.
fn tracked_files(path: &Path, text: &str) -> Vec<PathBuf> {
    let mut files = vec![path.to_owned()];
    if let Ok(RobotFile::Urdf(reference)) = dh_model::read_document("", text) {
        files.push(path.parent().unwrap_or(Path::new("")).join(&reference.urdf));
    }
    files.retain(|file| file.is_file());
    files
}

fn manifest_dir() -> Option<PathBuf> {
    std::env::var_os(MANIFEST_DIR_OVERRIDE)
        .or_else(|| std::env::var_os("CARGO_MANIFEST_DIR"))
        .map(PathBuf::from)
}

/// `[krate] "path"`, then any of the variant options (`, f32, batch`), with an optional
/// trailing comma.
fn split_input(input: TokenStream) -> syn::Result<(TokenStream, syn::LitStr, Variants)> {
    let mut tokens = input.into_iter().peekable();
    let krate = match tokens.next() {
        Some(TokenTree::Group(g)) if g.delimiter() == Delimiter::Bracket => g.stream(),
        _ => {
            return Err(syn::Error::new(
                Span::call_site(),
                "call this macro as `dh_dynamics::dh_robot!(\"robots/my_robot.yaml\")`",
            ))
        }
    };
    let rest: TokenStream = tokens.collect();
    let parser = |stream: syn::parse::ParseStream| -> syn::Result<(syn::LitStr, Variants)> {
        let literal: syn::LitStr = stream.parse().map_err(|e| {
            syn::Error::new(
                e.span(),
                "expected the robot file's path as a string literal, as in `dh_robot!(\"robots/my_robot.yaml\")`",
            )
        })?;
        let mut variants = Variants::default();
        while stream.peek(syn::Token![,]) {
            stream.parse::<syn::Token![,]>()?;
            if stream.is_empty() {
                break;
            }
            let option: syn::Ident = syn::ext::IdentExt::parse_any(stream).map_err(|e| {
                syn::Error::new(
                    e.span(),
                    format!(
                        "expected an option after the robot file's path: {}",
                        Variants::NAMES
                    ),
                )
            })?;
            if !variants.set(&option.to_string()) {
                return Err(syn::Error::new(
                    option.span(),
                    format!(
                        "unknown option `{option}`: after the robot file's path, dh_robot! takes {}",
                        Variants::NAMES
                    ),
                ));
            }
        }
        if !stream.is_empty() {
            return Err(stream.error("unexpected input after the robot file's path"));
        }
        Ok((literal, variants))
    };
    let (literal, variants) = syn::parse::Parser::parse2(parser, rest)?;
    Ok((krate, literal, variants))
}
