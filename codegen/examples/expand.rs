//! Prints the code `dh_robot!` generates for a robot file, formatted:
//! `cargo run -p dh-codegen --example expand -- robots/kuka_kr1000.yaml`.

fn main() {
    let Some(path) = std::env::args().nth(1) else {
        eprintln!("usage: expand <robot.yaml>");
        std::process::exit(2);
    };
    let text = match std::fs::read_to_string(&path) {
        Ok(text) => text,
        Err(e) => {
            eprintln!("cannot read {path}: {e}");
            std::process::exit(1);
        }
    };
    match dh_codegen::parse_robot(&path, &text) {
        Ok(robot) => print!("{}", dh_codegen::pretty(&robot, &path)),
        Err(error) => {
            eprintln!("{error}");
            std::process::exit(1);
        }
    }
}
