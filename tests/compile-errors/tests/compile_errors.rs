//! Every kind of bad robot file is a compile error of the `dh_robot!` call that names the
//! file, the key path and the line, and says what was expected (`tests/ui/*.stderr`).
//!
//! The cases are in this crate's `tests/ui` (`tests/ui_pass`: code that must compile); the robot
//! files they name live in the repository's `tests/ui/robots` and `tests/ui_pass` (the CLI's
//! tests read some of them too), so the macro resolves their paths from the repository's root.

// Minutes of nested builds: `.ci/run` runs it (`cargo test --workspace --test compile_errors -- --ignored`).
#[test]
#[ignore = "slow (nested builds of every case); .ci/run runs it"]
fn bad_robot_files_are_compile_errors() {
    // trybuild builds the cases in its own folder; point the macro at the repository's root.
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .ancestors()
        .nth(2)
        .expect("this crate lives in tests/compile-errors");
    std::env::set_var(dh_codegen::expand::MANIFEST_DIR_OVERRIDE, root);
    let cases = trybuild::TestCases::new();
    cases.compile_fail("tests/ui/*.rs");
    // And code that must compile whatever the caller's scope holds.
    cases.pass("tests/ui_pass/*.rs");
}
