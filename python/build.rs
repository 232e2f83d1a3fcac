//! Embeds the robot files bundled with dh-dynamics (the repository's `robots/` folder), so
//! that `dh_dynamics.Robot("kuka_kr1000.yaml")` finds them wherever the wheel is installed,
//! as `dh_robot!("kuka_kr1000.yaml")` does.

use std::fmt::Write as _;
use std::path::Path;

fn main() {
    let manifest = std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR");
    let robots = Path::new(&manifest).join("..").join("robots");
    println!("cargo:rerun-if-changed={}", robots.display());
    let mut names: Vec<String> = std::fs::read_dir(&robots)
        .unwrap_or_else(|e| panic!("the bundled robot files at {}: {e}", robots.display()))
        .filter_map(|entry| entry.ok())
        .map(|entry| entry.file_name().to_string_lossy().into_owned())
        .filter(|name| name.ends_with(".yaml"))
        .collect();
    names.sort();
    let mut table = String::from("/// Each bundled robot file's name and text, by name.\npub const BUNDLED: &[(&str, &str)] = &[\n");
    for name in &names {
        let path = robots
            .join(name)
            .canonicalize()
            .expect("a bundled robot file");
        println!("cargo:rerun-if-changed={}", path.display());
        let _ = writeln!(
            table,
            "    ({name:?}, include_str!({:?})),",
            path.display().to_string()
        );
    }
    table.push_str("];\n");
    let out = Path::new(&std::env::var("OUT_DIR").expect("cargo sets OUT_DIR")).join("bundled.rs");
    std::fs::write(out, table).expect("writing the bundled robots' table");
}
