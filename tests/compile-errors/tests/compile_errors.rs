//! Every kind of bad robot file is a compile error of the `dh_robot!` call that names the
//! file, the key path and the line, and says what was expected (`tests/ui/*.stderr`).

#[test]
fn bad_robot_files_are_compile_errors() {
    // trybuild builds the cases in its own folder; point the macro back at this crate.
    std::env::set_var(
        dh_codegen::expand::MANIFEST_DIR_OVERRIDE,
        env!("CARGO_MANIFEST_DIR"),
    );
    let cases = trybuild::TestCases::new();
    cases.compile_fail("tests/ui/*.rs");
    // And code that must compile whatever the caller's scope holds.
    cases.pass("tests/ui_pass/*.rs");
}
