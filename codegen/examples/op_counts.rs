//! Operation counts of every generated function, one JSON object per robot file:
//! `cargo run -p dh-codegen --example op_counts -- robots/*.yaml`.

fn main() {
    for path in std::env::args().skip(1) {
        let text = match std::fs::read_to_string(&path) {
            Ok(t) => t,
            Err(e) => {
                eprintln!("{path}: {e}");
                std::process::exit(1);
            }
        };
        let robot = match dh_codegen::parse_robot(&path, &text) {
            Ok(r) => r,
            Err(e) => {
                eprintln!("{e}");
                std::process::exit(1);
            }
        };
        let functions: Vec<String> = dh_codegen::op_counts(&robot)
            .iter()
            .map(|(f, c)| {
                format!(
                    "\"{}\": {{\"multiplications\": {}, \"additions\": {}, \"negations\": {}, \"sin_cos\": {}}}",
                    f.name(),
                    c.multiplications,
                    c.additions,
                    c.negations,
                    c.sin_cos
                )
            })
            .collect();
        println!(
            "{{\"file\": \"{path}\", \"name\": \"{}\", \"dof\": {}, {}}}",
            robot.name,
            robot.dof(),
            functions.join(", ")
        );
    }
}
