//! The identification study alone (the full case study runs it too): `cargo run --release -p
//! kuka-case-study --example identification`.

fn main() {
    let result = kuka_case_study::data::kuka_model().and_then(|file| {
        kuka_case_study::studies::identification::IdentificationStudy::run(
            &file,
            kuka_case_study::data::Sensor::Ideal,
        )
    });
    match result {
        Ok(study) => {
            let mut report = String::new();
            study.report(&mut report);
            print!("{report}");
            println!(
                "{}",
                serde_json::to_string_pretty(&study.summary()["identification"])
                    .unwrap_or_default()
            );
        }
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    }
}
