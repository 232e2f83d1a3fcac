use dh_codegen::{op_counts, parse_robot};
use std::path::Path;

#[test]
fn all_robot_files_parse_and_report_counts() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots");
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let text = std::fs::read_to_string(&path).unwrap();
        let robot =
            parse_robot(&path.display().to_string(), &text).unwrap_or_else(|e| panic!("{e}"));
        for (f, c) in op_counts(&robot) {
            println!("{} {}: {c}", robot.name, f.name());
        }
    }
}
