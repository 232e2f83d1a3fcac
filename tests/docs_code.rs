//! Every Rust block of README.md and docs/*.md is Rust: whole examples compile and run as
//! documentation tests (`src/lib.rs` includes the pages under `cfg(doctest)`), and this test
//! parses every block, fragments marked `rust,ignore` included, so that none rots into
//! pseudo-code. A block that is neither items nor statements fails with its file and line.

use std::path::{Path, PathBuf};

/// The pages users read, README first.
fn pages() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut pages = vec![root.join("README.md")];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(root.join("docs"))
        .expect("docs/ is readable")
        .map(|e| e.expect("a docs/ entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    docs.sort();
    pages.extend(docs);
    pages
}

/// Where the scan of a page is.
enum Scan {
    Prose,
    /// In a Rust block: its first line's number and its text so far.
    Rust(usize, String),
    /// In another language's block.
    Other,
}

/// Each fenced block whose info string starts with `rust`: its first line's number and text.
fn rust_blocks(text: &str) -> Vec<(usize, String)> {
    let mut blocks = Vec::new();
    let mut scan = Scan::Prose;
    for (k, line) in text.lines().enumerate() {
        let fence = line.trim_start().strip_prefix("```");
        scan = match (scan, fence) {
            (Scan::Prose, Some(info)) if info.trim().starts_with("rust") => {
                Scan::Rust(k + 2, String::new())
            }
            (Scan::Prose, Some(_)) => Scan::Other,
            (Scan::Rust(first, body), Some(_)) => {
                blocks.push((first, body));
                Scan::Prose
            }
            (Scan::Rust(first, mut body), None) => {
                // rustdoc's hidden lines (`# let x = 1;`) are code too.
                let code = line.strip_prefix("# ").unwrap_or(line);
                body.push_str(if code == "#" { "" } else { code });
                body.push('\n');
                Scan::Rust(first, body)
            }
            (Scan::Other, Some(_)) => Scan::Prose,
            (scan, None) => scan,
        };
    }
    blocks
}

/// Items, or statements of a function body.
fn parses(code: &str) -> Result<(), String> {
    if syn::parse_file(code).is_ok() {
        return Ok(());
    }
    syn::parse_str::<syn::Block>(&format!("{{\n{code}\n}}"))
        .map(|_| ())
        .map_err(|e| e.to_string())
}

#[test]
fn every_rust_block_of_the_docs_parses() {
    let mut checked = 0;
    let mut bad = Vec::new();
    for page in pages() {
        let text = std::fs::read_to_string(&page).expect("the page is readable");
        for (line, code) in rust_blocks(&text) {
            checked += 1;
            if let Err(error) = parses(&code) {
                bad.push(format!("{}:{line}: {error}", page.display()));
            }
        }
    }
    assert!(
        bad.is_empty(),
        "Rust blocks that do not parse:\n{}",
        bad.join("\n")
    );
    // README's example, and the docs' examples of payloads, variants and the joint monitor.
    assert!(checked >= 8, "only {checked} Rust blocks found");
}
