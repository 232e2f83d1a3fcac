//! The source article's case study on the KUKA KR 1000 titan, against a MuJoCo simulation in
//! the role of ADAMS (`validation/case_study.py` made the data; see its header for the
//! trajectory, controller and integrator).
//!
//! `cargo run --release -p kuka-case-study [-- --out DIR]`
//!
//! Prints the article's Table 2 (maximum error per axis, in percent, of the theoretical
//! compensation against the simulated sensor: 100 max_t |theory - simulation| divided by
//! max_t |simulation|) for the simulator's exact joint state and for a state estimated from the
//! encoder positions alone, plus the compensated reading (raw - compensation), then collision
//! detection on simulated contacts. Writes the figures (SVG and PNG), the identified robot
//! file and `summary.json` to DIR (default `target/kuka_case_study` in the workspace).

use kuka_case_study::evaluation::{self, CollisionStudy, Compensation};
use kuka_case_study::fused::{self, FusedStudy};
use kuka_case_study::identification::IdentificationStudy;
use kuka_case_study::{carrying, data, plots, report};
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
    let (dt, positions) = data::load_encoder()?;
    let compensation = Compensation::new(data::load_simulation()?, dt, &positions)?;
    report::print_compensation(&compensation);
    std::fs::create_dir_all(&out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;

    // The four studies share nothing: two run on another thread while this one runs the
    // others (CI has two cores); each is printed in this order once done.
    let (drives, sensor) = std::thread::scope(|scope| {
        let drives = scope.spawn(|| -> Result<_, String> {
            let model = data::kuka_model()?;
            // Identification of a robot further off its file, through `dh identify`'s code path.
            let identification = IdentificationStudy::run(&model)?;
            // Detection fusing the base sensor with the drives' torques (joint friction simulated).
            let fused = FusedStudy::run(&model, fused::FUSED_REPEATS, evaluation::HOUR)?;
            Ok((identification, fused))
        });
        let sensor = (|| -> Result<_, String> {
            // Collision detection on simulated contacts, with the exact model and with mismatch.
            let collision = CollisionStudy::run()?;
            // Carrying loads: grasps and releases announced, payloads estimated, contacts meanwhile.
            let carrying = carrying::evaluate_carrying(
                &carrying::load_carrying(carrying::CARRYING)?,
                carrying::carrying_config(),
                2031,
                carrying::CARRYING_REPEATS,
                evaluation::HOUR,
            );
            Ok((collision, carrying))
        })();
        let drives = drives
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
        (drives, sensor)
    });
    let (collision, carrying) = sensor?;
    let (identification, fused) = drives?;
    report::print_collision_study(&collision);
    report::write(
        &out,
        "kuka_kr1000_identified.yaml",
        &report::identified_yaml(&collision),
    )?;
    plots::write_all(&out, &compensation, &collision)?;
    report::print_carrying(&carrying);
    identification.print();
    fused.print();
    report::write(
        &out,
        "summary.json",
        &report::summary_text(
            &compensation,
            &collision,
            &carrying,
            &identification,
            &fused,
        )?,
    )?;
    println!("\nPlots and summary.json written to {}", out.display());
    Ok(())
}

fn main() {
    if let Err(error) = run() {
        eprintln!("error: {error}");
        std::process::exit(1);
    }
}
