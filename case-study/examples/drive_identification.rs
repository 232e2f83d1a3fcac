//! The identification from joint torques alone (the full case study runs it too):
//! `cargo run --release -p kuka-case-study --example drive_identification [-- --json]`
//! (`--json`: also its part of `summary.json`).

use kuka_case_study::studies::drive_identification::DriveIdentificationStudy;

fn main() {
    let json = std::env::args().any(|a| a == "--json");
    match DriveIdentificationStudy::run() {
        Ok(study) => {
            let mut report = String::new();
            study.report(&mut report);
            print!("{report}");
            if json {
                let text = serde_json::to_string_pretty(&study.summary()).unwrap_or_default();
                println!("{text}");
            }
        }
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    }
}
