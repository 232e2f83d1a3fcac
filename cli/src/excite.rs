//! `dh excite`: an excitation trajectory for identification, as CSV (`t, q1.., qd1.., qdd1..`).

use dh_identification::excitation::{self, design, ExcitationConfig};
use dh_model::Loaded;
use indicatif::{ProgressBar, ProgressStyle};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// `--criterion`: what the search optimises (both figures are reported either way).
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum Criterion {
    /// The smallest condition number of the stacked base regressor, columns scaled.
    Condition,
    /// The largest log-determinant of the base parameters' information matrix.
    DOptimal,
}

impl From<Criterion> for excitation::Criterion {
    fn from(criterion: Criterion) -> Self {
        match criterion {
            Criterion::Condition => excitation::Criterion::ConditionNumber,
            Criterion::DOptimal => excitation::Criterion::DOptimal,
        }
    }
}

pub struct Options {
    pub seconds: f64,
    pub rate: f64,
    pub config: ExcitationConfig,
}

pub fn run(loaded: &Loaded, out: &Path, options: &Options) -> Result<String, String> {
    if !(options.seconds.is_finite() && options.seconds > 0.0) {
        return Err(format!("--seconds must be > 0, found {}", options.seconds));
    }
    if !(options.rate.is_finite() && options.rate > 0.0 && options.rate <= 1e5) {
        return Err(format!(
            "--rate must be within 0 and 100000 Hz, found {}",
            options.rate
        ));
    }
    let rows = rows(options)?;
    let inputs: Vec<&Path> = loaded.files.iter().map(PathBuf::as_path).collect();
    crate::output::refuse_inputs(out, &inputs)?;
    let robot = &loaded.robot;
    let bar = ProgressBar::new(options.config.candidates as u64);
    bar.set_style(
        ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} candidates ({eta})")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_message("optimising the excitation");
    let found = design(robot, &options.config, |k| bar.set_position(k as u64))?;
    bar.finish_and_clear();
    let n = robot.dof();
    let shown = |e: csv::Error| format!("{}: {e}", out.display());
    crate::output::write_atomically(out, |file| {
        let mut writer = csv::Writer::from_writer(file);
        let mut header = vec!["t".to_owned()];
        for prefix in ["q", "qd", "qdd"] {
            header.extend((1..=n).map(|i| format!("{prefix}{i}")));
        }
        writer.write_record(&header).map_err(shown)?;
        for k in 0..rows {
            let t = k as f64 / options.rate;
            let [q, qd, qdd] = found.excitation.state(t);
            let record: Vec<String> = std::iter::once(t)
                .chain(q)
                .chain(qd)
                .chain(qdd)
                .map(|v| v.to_string())
                .collect();
            writer.write_record(&record).map_err(shown)?;
        }
        writer
            .flush()
            .map_err(|e| format!("{}: {e}", out.display()))
    })?;
    let mut report = String::new();
    let _ = writeln!(
        report,
        "{}: {} s at {} Hz ({rows} rows), period {} s, {} harmonics per joint",
        out.display(),
        options.seconds,
        options.rate,
        options.config.period,
        options.config.harmonics
    );
    let optimised = match options.config.criterion {
        excitation::Criterion::ConditionNumber => "the condition number (--criterion condition)",
        excitation::Criterion::DOptimal => "the log-determinant (--criterion d-optimal)",
    };
    let _ = writeln!(
        report,
        "the base regressor stacked over one period ({} base parameters), optimised for {optimised}:",
        found.base_parameters
    );
    let _ = writeln!(
        report,
        "  condition number (columns scaled): {:.1} (best random candidate {:.1})",
        found.condition_number, found.first_condition_number
    );
    let _ = writeln!(
        report,
        "  log-determinant of the information per state / P (unscaled, SI): {:.3} (best random candidate {:.3})",
        found.log_det_per_parameter, found.first_log_det_per_parameter
    );
    for (joint, (low, high, velocity, acceleration)) in robot.joints.iter().zip(&found.limits) {
        let l = &joint.limits;
        let defaulted: Vec<&str> = [
            ("position", l.position.is_none()),
            ("velocity", l.velocity.is_none()),
            ("acceleration", l.acceleration.is_none()),
        ]
        .iter()
        .filter(|(_, missing)| *missing)
        .map(|(what, _)| *what)
        .collect();
        // Say which limits are the defaults: a URDF gives no acceleration, and may give
        // no range or speed.
        let default = match defaulted.as_slice() {
            [] => String::new(),
            [_, _, _] => " (defaults: the file gives no limits)".to_owned(),
            some => format!(" (defaults for {}: the file gives none)", some.join(", ")),
        };
        let unit = match joint.kind {
            dh_model::JointKind::Revolute => "rad",
            dh_model::JointKind::Prismatic => "m",
        };
        let _ = writeln!(
            report,
            "  {:<24} q in [{low:.4}, {high:.4}] {unit}, |qd| <= {velocity:.4} {unit}/s, |qdd| <= {acceleration:.4} {unit}/s^2{default}",
            joint.name
        );
    }
    let _ = writeln!(
        report,
        "The trajectory starts at q(0), moving: bring the robot there and up to speed before logging."
    );
    Ok(report)
}

/// The most rows `dh excite` writes: about three hours at 1 kHz, a file of some gigabytes.
const MAX_ROWS: f64 = 1e7;

/// How many rows `--seconds` at `--rate` make, within [`MAX_ROWS`].
fn rows(options: &Options) -> Result<usize, String> {
    let rows = (options.seconds * options.rate).round() + 1.0;
    if rows > MAX_ROWS {
        return Err(format!(
            "--seconds {} at --rate {} Hz makes {rows:.3e} rows; at most {MAX_ROWS:.0e} are written (a shorter log, or a lower rate)",
            shown(options.seconds),
            shown(options.rate)
        ));
    }
    Ok(rows as usize)
}

/// A number as a user would write it: in full, or with an exponent once it is large.
fn shown(v: f64) -> String {
    match v.abs() >= 1e6 {
        true => format!("{v:e}"),
        false => format!("{v}"),
    }
}
