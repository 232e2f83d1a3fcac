//! The source article's case study on the KUKA KR 1000 titan, against a MuJoCo simulation in
//! the role of ADAMS (`validation/case_study.py` made the data; see its header for the
//! trajectory, controller and integrator).
//!
//! `cargo run --release -p kuka-case-study [-- --out DIR]`
//!
//! Runs the studies of [`kuka_case_study::studies`]: the article's Table 2 (maximum error per
//! axis, in percent, of the theoretical compensation against the simulated sensor) for the
//! simulator's exact joint state and for a state estimated from the encoder positions alone,
//! then collision detection on simulated contacts (exact model, mismatch, identification,
//! carrying loads, fused with the drives), and identification from joint-torque logs. Shows each study's progress (a spinner on a
//! terminal, a line when done otherwise) and closes with a screen of headlines
//! ([`kuka_case_study::headlines`]). Writes every study's full tables (`report.txt`), the
//! figures (SVG and PNG), the identified robot file and `summary.json` to DIR: by default
//! `kuka_case_study` in the target folder (`$CARGO_TARGET_DIR` when set, else the workspace's
//! `target/`).

use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use kuka_case_study::data::Sensor;
use kuka_case_study::settings::HOUR;
use kuka_case_study::studies::carrying::CarryingStudy;
use kuka_case_study::studies::clean_logs::CleanLogStudy;
use kuka_case_study::studies::collision::CollisionStudy;
use kuka_case_study::studies::compensation::CompensationStudy;
use kuka_case_study::studies::drive_identification::DriveIdentificationStudy;
use kuka_case_study::studies::fused::{FusedStudy, FUSED_REPEATS};
use kuka_case_study::studies::identification::IdentificationStudy;
use kuka_case_study::studies::measured::{MeasuredStudy, MEASURED_REPEATS};
use kuka_case_study::studies::mismatch::MismatchStudy;
use kuka_case_study::{data, headlines, plots, report};
use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;

fn out_dir() -> Result<PathBuf, String> {
    let mut args = std::env::args().skip(1);
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../target")));
    let mut out = target.join("kuka_case_study");
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--out" => out = PathBuf::from(args.next().ok_or("--out needs a folder")?),
            "-h" | "--help" => {
                return Err(
                    "usage: kuka_case_study [--out DIR]  (default: kuka_case_study in the target folder)"
                        .into(),
                )
            }
            other => {
                return Err(format!(
                    "unknown argument `{other}`; usage: kuka_case_study [--out DIR]"
                ))
            }
        }
    }
    Ok(out)
}

/// Each study's progress: a spinner per running study on a terminal, a line per finished
/// study otherwise (CI logs, pipes).
struct Progress {
    bars: Option<MultiProgress>,
}

impl Progress {
    fn new() -> Progress {
        let terminal = std::io::stderr().is_terminal();
        Progress {
            bars: terminal.then(|| MultiProgress::with_draw_target(ProgressDrawTarget::stderr())),
        }
    }

    /// Runs `study`, showing `name` while it runs and its time once done.
    fn run<T>(&self, name: &str, study: impl FnOnce() -> Result<T, String>) -> Result<T, String> {
        let start = Instant::now();
        let bar = self.bars.as_ref().map(|bars| {
            let bar = bars.add(ProgressBar::new_spinner());
            bar.set_style(
                ProgressStyle::with_template("{spinner} {elapsed:>4} {msg}")
                    .unwrap_or_else(|_| ProgressStyle::default_spinner()),
            );
            bar.set_message(name.to_owned());
            bar.enable_steady_tick(std::time::Duration::from_millis(200));
            bar
        });
        let result = study();
        let seconds = start.elapsed().as_secs_f64();
        let verdict = if result.is_ok() { "done" } else { "failed" };
        let line = format!("{name}: {verdict} in {seconds:.0} s");
        match bar {
            Some(bar) => bar.finish_with_message(line),
            None => eprintln!("{line}"),
        }
        result
    }
}

impl Progress {
    /// Runs `study` under the ideal sensor, then under the real one.
    fn both<T>(
        &self,
        name: &str,
        study: impl Fn(Sensor) -> Result<T, String>,
    ) -> Result<(T, T), String> {
        let ideal = self.run(name, || study(Sensor::Ideal))?;
        let real = self.run(&format!("{name}, real sensor"), || study(Sensor::Real))?;
        Ok((ideal, real))
    }
}

/// A study's run under the ideal (`.0`) or the real sensor (`.1`).
fn pick<T>(pair: &(T, T), sensor: Sensor) -> &T {
    match sensor {
        Sensor::Ideal => &pair.0,
        Sensor::Real => &pair.1,
    }
}

fn run() -> Result<(), String> {
    let out = out_dir()?;
    std::fs::create_dir_all(&out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    eprintln!(
        "KUKA KR 1000 titan case study: nine studies on MuJoCo data (those of the base sensor \
         under an ideal and a real sensor), a few minutes; full tables go to {}",
        out.display()
    );
    let progress = Progress::new();
    let compensation = progress.run(
        "compensation (the article's Table 2)",
        CompensationStudy::run,
    )?;
    let robot = data::kuka_model()?;

    // The studies share nothing: some run on another thread while this one runs the others
    // (CI has two cores). Those of the base sensor run under the ideal and the real sensor.
    let (drives, sensor) = std::thread::scope(|scope| {
        let drives = scope.spawn(|| -> Result<_, String> {
            let identification = progress.both("identification from the sensor", |sensor| {
                IdentificationStudy::run(&robot, sensor)
            })?;
            let fused = progress.both("fused detection: base sensor and drives", |sensor| {
                FusedStudy::run(&robot, FUSED_REPEATS, HOUR, sensor)
            })?;
            let measured = progress.run("measured state and real sensor only", || {
                MeasuredStudy::run(&robot, MEASURED_REPEATS, HOUR)
            })?;
            Ok((identification, fused, measured))
        });
        let sensor = (|| -> Result<_, String> {
            let collision = progress.both("collision, exact model", |sensor| {
                CollisionStudy::run(&robot, sensor)
            })?;
            let mismatch = progress.both("model mismatch and identified", |sensor| {
                MismatchStudy::run(&robot, sensor)
            })?;
            let clean_logs = progress.run("identification on clean logs", CleanLogStudy::run)?;
            let torques = progress.run(
                "identification from joint torques",
                DriveIdentificationStudy::run,
            )?;
            let carrying = progress.both("carrying loads", CarryingStudy::run)?;
            Ok((collision, mismatch, carrying, clean_logs, torques))
        })();
        let drives = drives
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
        (drives, sensor)
    });
    let (collision, mismatch, carrying, clean_logs, torques) = sensor?;
    let (identification, fused, measured) = drives?;

    let mut full = String::new();
    compensation.report(&mut full);
    for sensor in Sensor::BOTH {
        let _ = writeln!(
            full,
            "\n==== The base sensor's studies, {} ({}) ====",
            sensor.name(),
            sensor.description()
        );
        pick(&collision, sensor).report(pick(&mismatch, sensor), &mut full);
        pick(&mismatch, sensor).report(&mut full);
        pick(&carrying, sensor).report(&mut full);
        pick(&identification, sensor).report(&mut full);
        pick(&fused, sensor).report(&mut full);
    }
    let _ = writeln!(
        full,
        "\n==== Identification on clean logs and from joint torques; measured state only ===="
    );
    clean_logs.report(&mut full);
    torques.report(&mut full);
    measured.report(&mut full);
    report::write(&out, "report.txt", &full)?;
    report::write(
        &out,
        "kuka_kr1000_identified.yaml",
        &mismatch.0.identified_yaml(),
    )?;
    plots::write_all(&out, &compensation, &collision.0, &mismatch.0)?;
    let parts = [
        compensation.summary(),
        collision.0.summary(),
        report::under_real_sensor(collision.1.summary()),
        mismatch.0.summary(),
        report::under_real_sensor(mismatch.1.summary()),
        carrying.0.summary(),
        report::under_real_sensor(carrying.1.summary()),
        identification.0.summary(),
        report::under_real_sensor(identification.1.summary()),
        clean_logs.summary(),
        torques.summary(),
        fused.0.summary(),
        report::under_real_sensor(fused.1.summary()),
        measured.summary(),
    ];
    let summary = report::summary_text(parts)?;
    report::write(&out, "summary.json", &summary)?;
    let merged: serde_json::Value = serde_json::from_str(&summary).map_err(|e| e.to_string())?;
    println!("\n{}", headlines::screen(&headlines::headlines(&merged)));
    println!(
        "Full tables: {}; figures: summary.json, plots and the identified robot file beside it \
         (what each study shows: docs/case-study.md)",
        out.join("report.txt").display()
    );
    Ok(())
}

fn main() {
    if let Err(error) = run() {
        eprintln!("error: {error}");
        std::process::exit(1);
    }
}
