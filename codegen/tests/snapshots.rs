//! The generated code of every robot file, formatted, for review. `cargo insta review` after a
//! change; CI never writes snapshots, so the committed `.snap` files are the expectation.

use dh_codegen::{parse_robot, pretty};

#[test]
fn generated_code_of_every_robot_file() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
        .collect();
    files.sort();
    assert!(files.len() >= 3);
    for path in files {
        let display = format!("robots/{}", path.file_name().unwrap().to_string_lossy());
        let robot = parse_robot(&display, &std::fs::read_to_string(&path).unwrap()).unwrap();
        let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
        insta::assert_snapshot!(stem, pretty(&robot, &display));
    }
}
