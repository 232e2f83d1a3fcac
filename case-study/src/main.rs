//! The source article's case study on the KUKA KR 1000 titan, against a MuJoCo simulation in
//! the role of ADAMS (`validation/case_study.py` made the data; see its header for the
//! trajectory, controller and integrator).
//!
//! `cargo run --release -p kuka-case-study [-- --out DIR]`
//!
//! Runs the studies of [`kuka_case_study::studies`] and prints each: the article's Table 2
//! (maximum error per axis, in percent, of the theoretical compensation against the simulated
//! sensor) for the simulator's exact joint state and for a state estimated from the encoder
//! positions alone, plus the compensated reading (raw - compensation), then collision
//! detection on simulated contacts (exact model, mismatch, identification, carrying loads,
//! fused with the drives). Writes the figures (SVG and PNG), the identified robot file and
//! `summary.json` to DIR (default `target/kuka_case_study` in the workspace).

use kuka_case_study::settings::HOUR;
use kuka_case_study::studies::carrying::CarryingStudy;
use kuka_case_study::studies::clean_logs::CleanLogStudy;
use kuka_case_study::studies::collision::CollisionStudy;
use kuka_case_study::studies::compensation::CompensationStudy;
use kuka_case_study::studies::fused::{FusedStudy, FUSED_REPEATS};
use kuka_case_study::studies::identification::IdentificationStudy;
use kuka_case_study::studies::mismatch::MismatchStudy;
use kuka_case_study::{data, plots, report};
use std::path::PathBuf;

fn out_dir() -> Result<PathBuf, String> {
    let mut args = std::env::args().skip(1);
    let mut out = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../target/kuka_case_study"
    ));
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--out" => out = PathBuf::from(args.next().ok_or("--out needs a folder")?),
            other => {
                return Err(format!(
                    "unknown argument `{other}`; usage: kuka_case_study [--out DIR]"
                ))
            }
        }
    }
    Ok(out)
}

fn run() -> Result<(), String> {
    let out = out_dir()?;
    let compensation = CompensationStudy::run()?;
    compensation.print();
    std::fs::create_dir_all(&out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let robot = data::kuka_model()?;

    // The studies share nothing: two run on another thread while this one runs the others
    // (CI has two cores); each is printed in this order once done.
    let (drives, sensor) = std::thread::scope(|scope| {
        let drives = scope.spawn(|| -> Result<_, String> {
            let identification = IdentificationStudy::run(&robot)?;
            let fused = FusedStudy::run(&robot, FUSED_REPEATS, HOUR)?;
            Ok((identification, fused))
        });
        let sensor = (|| -> Result<_, String> {
            let collision = CollisionStudy::run(&robot)?;
            let mismatch = MismatchStudy::run(&robot)?;
            let clean_logs = CleanLogStudy::run()?;
            Ok((collision, mismatch, CarryingStudy::run()?, clean_logs))
        })();
        let drives = drives
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
        (drives, sensor)
    });
    let (collision, mismatch, carrying, clean_logs) = sensor?;
    let (identification, fused) = drives?;

    collision.print(&mismatch);
    mismatch.print();
    report::write(
        &out,
        "kuka_kr1000_identified.yaml",
        &mismatch.identified_yaml(),
    )?;
    plots::write_all(&out, &compensation, &collision, &mismatch)?;
    carrying.print();
    identification.print();
    clean_logs.print();
    fused.print();
    let summary = report::summary_text([
        compensation.summary(),
        collision.summary(),
        mismatch.summary(),
        carrying.summary(),
        identification.summary(),
        clean_logs.summary(),
        fused.summary(),
    ])?;
    report::write(&out, "summary.json", &summary)?;
    println!("\nPlots and summary.json written to {}", out.display());
    Ok(())
}

fn main() {
    if let Err(error) = run() {
        eprintln!("error: {error}");
        std::process::exit(1);
    }
}
