//! The runtime model must not drag proc-macro machinery into tools that only identify or
//! convert robots, nor log reading into the proc macro: its dependency tree (normal and build
//! edges) holds no syn, quote, proc-macro2 or prettyplease, and no csv (`dh-identification`'s).

use std::process::Command;

#[test]
fn no_proc_macro_crates_in_the_runtime_model() {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let manifest = concat!(env!("CARGO_MANIFEST_DIR"), "/Cargo.toml");
    let output = Command::new(cargo)
        .args(["tree", "--manifest-path", manifest, "-p", "dh-model"])
        .args(["-e", "normal,build", "--prefix", "none", "--offline"])
        .output()
        .expect("cargo runs");
    assert!(
        output.status.success(),
        "cargo tree failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    let tree = String::from_utf8(output.stdout).unwrap();
    assert!(tree.lines().any(|l| l.starts_with("dh-core ")), "{tree}");
    for forbidden in [
        "syn",
        "quote",
        "proc-macro2",
        "prettyplease",
        "dh-codegen",
        "csv",
        "dh-identification",
    ] {
        let found: Vec<&str> = tree
            .lines()
            .filter(|line| line.split(' ').next() == Some(forbidden))
            .collect();
        assert!(
            found.is_empty(),
            "dh-model depends on {forbidden}: {found:?}"
        );
    }
}
