//! Reads robot files and reports how long each took: `cargo run --release -p dh-model
//! --example check_file -- FILE...`. Used to check the bounds on hostile files.

fn main() {
    for path in std::env::args().skip(1) {
        let start = std::time::Instant::now();
        let result = dh_model::Robot::from_path(&path);
        let elapsed = start.elapsed();
        match result {
            Ok(robot) => println!("{path}: ok, {} joints, {elapsed:?}", robot.dof()),
            Err(e) => {
                let lines = e.lines();
                println!(
                    "{path}: {} problems reported in {elapsed:?}; first: {}; last: {}",
                    lines.len(),
                    lines[0],
                    lines[lines.len() - 1]
                );
            }
        }
    }
}
