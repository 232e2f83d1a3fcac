//! The measured study (real sensor, motor encoders and drive torques only; the base momentum
//! monitor and the joint monitor on one identified file) alone (the full case study runs it
//! too): `cargo run --release -p kuka-case-study --example measured [-- SECONDS REPEATS]`.

use kuka_case_study::data;
use kuka_case_study::studies::measured::{MeasuredStudy, MEASURED_REPEATS};

fn main() {
    let mut args = std::env::args().skip(1);
    let seconds: f64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(3600.0);
    let repeats: usize = (args.next().and_then(|a| a.parse().ok())).unwrap_or(MEASURED_REPEATS);
    let run = || -> Result<(), String> {
        let study = MeasuredStudy::run(&data::kuka_model()?, repeats, seconds)?;
        let mut report = String::new();
        study.report(&mut report);
        print!("{report}");
        println!(
            "{}",
            serde_json::to_string_pretty(&study.summary()).map_err(|e| e.to_string())?
        );
        Ok(())
    };
    if let Err(e) = run() {
        eprintln!("{e}");
        std::process::exit(1);
    }
}
