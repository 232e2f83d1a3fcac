//! The fused study (the base sensor and the drives' torques together) alone (the full case
//! study runs it too): `cargo run --release -p kuka-case-study --example fused [-- SECONDS
//! REPEATS]`.

use kuka_case_study::data;
use kuka_case_study::studies::fused;

fn main() {
    let mut args = std::env::args().skip(1);
    let seconds: f64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(3600.0);
    let repeats: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(4);
    let run = || -> Result<(), String> {
        let study =
            fused::FusedStudy::run(&data::kuka_model()?, repeats, seconds, data::Sensor::Ideal)?;
        let mut report = String::new();
        study.report(&mut report);
        print!("{report}");
        Ok(())
    };
    if let Err(e) = run() {
        eprintln!("{e}");
        std::process::exit(1);
    }
}
