//! `dh identify`: the robot's inertial parameters and the sensor's offset from a log, a report
//! of the residuals before and after on the training part and on the held-out end, and the
//! identified robot file; which source to fit (the sensor, the joint torques, both), and the
//! pieces the three reports share.

use dh_identification::log::{read_log, DerivativeFilter, Log, MAX_LOG_BYTES};
use dh_identification::{
    identify_log, IdentifyOptions, LogIdentification, LogIdentificationConfig, Prior, Seen,
};
use dh_model::robot_file::to_yaml;
use dh_model::{read_text, Loaded, Robot};
use indicatif::ProgressBar;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

pub fn read(loaded: &Loaded, path: &Path, cutoff: f64) -> Result<Log, String> {
    let shown = path.to_string_lossy();
    let text =
        read_text(path, MAX_LOG_BYTES).map_err(|e| format!("{shown}: cannot read the log: {e}"))?;
    read_log(
        &shown,
        &text,
        loaded.robot.dof(),
        &DerivativeFilter { cutoff_hz: cutoff },
    )
    .map_err(|e| e.to_string())
}

pub fn axes(values: &[f64; 6]) -> String {
    values.map(|v| format!("{v:9.3}")).join(" ")
}

/// How `dh identify` runs, from its arguments.
pub struct Options {
    pub held_out: f64,
    /// One value, two (forces, moments) or six; none: estimated.
    pub sigma: Vec<f64>,
    /// The torques': one value or one per joint; none: estimated.
    pub sigma_torques: Vec<f64>,
    pub total_mass: Option<f64>,
    pub cutoff: f64,
    pub plots: Option<PathBuf>,
    pub from: Option<Source>,
}

/// What `dh identify` (and `dh payload`) fits.
#[derive(Clone, Copy, Debug, PartialEq, clap::ValueEnum)]
pub enum Source {
    /// The base sensor's readings fx..mz.
    Sensor,
    /// The joint torques tau1..tauN.
    Torques,
    /// Both at once: one parameter vector explaining both.
    Both,
}

/// What to fit: as asked (which the log must have), or what the log has: both where it has
/// both.
pub fn source(log: &Log, asked: Option<Source>) -> Result<Source, String> {
    let (sensor, torques) = (log.wrench.is_some(), log.tau.is_some());
    let n = log.q.first().map_or(0, Vec::len);
    let needs_sensor = |what: &str| {
        format!("--from {what} needs the sensor's fx..mz columns, which the log does not have")
    };
    let needs_torques = |what: &str| {
        format!("--from {what} needs the joint torques tau1..tau{n}, which the log does not have")
    };
    match asked {
        Some(Source::Sensor) if !sensor => Err(needs_sensor("sensor")),
        Some(Source::Torques) if !torques => Err(needs_torques("torques")),
        Some(Source::Both) if !sensor => Err(needs_sensor("both")),
        Some(Source::Both) if !torques => Err(needs_torques("both")),
        Some(source) => Ok(source),
        None => Ok(match (sensor, torques) {
            (true, true) => Source::Both,
            (false, true) => Source::Torques,
            _ => Source::Sensor,
        }),
    }
}

/// `--sigma` as six values per axis, or `None` to estimate them.
pub fn noise(sigma: &[f64]) -> Result<Option<[f64; 6]>, String> {
    match *sigma {
        [] => Ok(None),
        [all] => Ok(Some([all; 6])),
        [force, moment] => Ok(Some([force, force, force, moment, moment, moment])),
        [fx, fy, fz, mx, my, mz] => Ok(Some([fx, fy, fz, mx, my, mz])),
        _ => Err(format!(
            "--sigma takes one value, two (forces, moments) or six (fx..mz), found {}",
            sigma.len()
        )),
    }
}

pub fn run(
    loaded: &Loaded,
    log_path: &Path,
    out: &Path,
    options: &Options,
) -> Result<String, String> {
    let inputs: Vec<&Path> = std::iter::once(log_path)
        .chain(loaded.files.iter().map(PathBuf::as_path))
        .collect();
    crate::output::refuse_inputs(out, &inputs)?;
    let spinner = ProgressBar::new_spinner();
    spinner.set_message(format!("reading {}", log_path.display()));
    let log = read(loaded, log_path, options.cutoff)?;
    match source(&log, options.from).map_err(|e| format!("{}: {e}", log_path.display()))? {
        Source::Sensor => {}
        Source::Torques => {
            spinner.finish_and_clear();
            return crate::identify_torques::run(loaded, &log, log_path, out, options);
        }
        Source::Both => {
            spinner.set_message(format!(
                "identifying from {} rows of both sources",
                log.t.len()
            ));
            let text = crate::identify_combined::run(loaded, &log, log_path, out, options);
            spinner.finish_and_clear();
            return text;
        }
    }
    if !options.sigma_torques.is_empty() {
        return Err("--sigma-torques is for a fit of the joint torques (--from torques or --from both); the sensor's noise is --sigma".into());
    }
    let config = LogIdentificationConfig {
        held_out: options.held_out,
        options: IdentifyOptions {
            prior: Prior::default(),
            noise: noise(&options.sigma)?,
            total_mass: options.total_mass,
        },
    };
    config.options.validate()?;
    spinner.set_message(format!("identifying from {} rows", log.t.len()));
    let result = identify_log(&loaded.robot, &log, &config)
        .map_err(|e| format!("{}: {e}", log_path.display()))?;
    spinner.finish_and_clear();
    write_identified(
        loaded,
        &result.identified.robot,
        &format!(
            "{} ({} rows trained, {} held out)",
            log_path.display(),
            result.training_rows,
            result.held_out_rows
        ),
        out,
    )?;
    let mut text = report(&result, &log, out, options.sigma.is_empty());
    if let Some(dir) = &options.plots {
        let written = crate::identify_plots::write_figures(dir, &loaded.robot, &result, &log)?;
        let _ = writeln!(text, "Figures: {}", written.join(", "));
    }
    Ok(text)
}

/// Writes `robot` to `out` as `<name>_identified`, "identified by `dh identify` from" `from`.
pub fn write_identified(
    loaded: &Loaded,
    robot: &Robot,
    from: &str,
    out: &Path,
) -> Result<(), String> {
    let name = format!("{}_identified", loaded.robot.name);
    let text = to_yaml(
        robot,
        &name,
        &format!("identified by `dh identify` from {from}"),
    );
    crate::output::write_atomically(out, |file| {
        (file.write_all(text.as_bytes())).map_err(|e| format!("{}: {e}", out.display()))
    })
}

/// The residual table's rows, each model's on the training part and, where there is one, on
/// the held-out part (the file model, the identified robot, least squares), with the note on
/// least squares; `values` writes a row's numbers after `indent`.
pub fn residual_rows<V: ?Sized>(
    text: &mut String,
    indent: &str,
    training: [&V; 3],
    held_out: Option<[&V; 3]>,
    values: impl Fn(&V) -> String,
) {
    let models = ["file model    ", "identified    ", "least squares "];
    let parts = std::iter::once(("training", training)).chain(held_out.map(|h| ("held out", h)));
    for (part, rows) in parts {
        for (model, row) in models.iter().zip(rows) {
            let _ = writeln!(text, "  {part}, {model}{indent}{}", values(row));
        }
    }
    let _ = writeln!(
        text,
        "  (least squares: the identifiable subset fitted freely, no prior and no physical \
         constraint: what the data allow)"
    );
}

/// A parameter's standard deviation, or why it has none.
pub fn spread(seen: &Seen) -> String {
    match seen {
        Seen::Identified { standard_deviation } => format!("{standard_deviation:>10.2e}"),
        Seen::Confounded { .. } => "    held (offset)".to_owned(),
        Seen::NotExcited => "    held (not excited)".to_owned(),
    }
}

/// A list, or "none".
pub fn listed(items: &[String], separator: &str) -> String {
    if items.is_empty() {
        "none".to_owned()
    } else {
        items.join(separator)
    }
}

/// The rows each part of the fit took, where qd and qdd came from, and the log's notes: the
/// same lines for every fit.
pub(crate) fn write_rows_and_notes(text: &mut String, training: usize, held_out: usize, log: &Log) {
    let _ = writeln!(
        text,
        "Rows: {training} for training, {held_out} held out (the log's end); qd and qdd {}",
        log.estimated
    );
    for note in log.notes() {
        let _ = writeln!(text, "{note}");
    }
}

fn report(result: &LogIdentification, log: &Log, out: &Path, estimated: bool) -> String {
    let id = &result.identified;
    let mut text = String::new();
    let _ = writeln!(text, "Identified robot file: {}", out.display());
    crate::identify::write_rows_and_notes(
        &mut text,
        result.training_rows,
        result.held_out_rows,
        log,
    );
    let _ = writeln!(
        text,
        "Noise per axis ({}): {}",
        if estimated {
            "estimated from what the fit leaves"
        } else {
            "as given"
        },
        axes(&id.noise)
    );
    let _ = writeln!(
        text,
        "Residual RMS per axis (N, N*m)        fx        fy        fz        mx        my        mz"
    );
    residual_rows(
        &mut text,
        "  ",
        [
            &result.training_before,
            &result.training_after,
            &id.rms_least_squares,
        ],
        (result.held_out_rows > 0).then_some([
            &result.held_out_before,
            &result.held_out_after,
            &result.held_out_least_squares,
        ]),
        axes,
    );
    let _ = writeln!(
        text,
        "Sensor offset: {}",
        axes(&id.sensor_offset.to_array())
    );
    let identified = id.base.len() - id.held().count();
    let _ = writeln!(
        text,
        "Condition number of the identifiable subset ({identified} of {} base parameters, with the offsets; columns scaled): {:.1}",
        id.base.len(),
        id.condition_number
    );
    write_consistency(&mut text, id.constrained, false);
    let _ = writeln!(
        text,
        "Base parameters ({}): file, identified, least squares, standard deviation from the data",
        id.base.len()
    );
    for (k, b) in id.base.iter().enumerate() {
        let _ = writeln!(
            text,
            "  beta[{k}] = {:<60} {:>12.5} {:>12.5} {:>12.5} {}",
            b.formula,
            b.file,
            b.identified,
            b.least_squares,
            spread(&b.seen)
        );
    }
    let _ = writeln!(
        text,
        "Confounded with the sensor offset (no log can separate them):\n  {}",
        listed(&id.confounded(), "\n  ")
    );
    let not_excited: Vec<String> = id
        .base
        .iter()
        .filter(|b| b.seen == Seen::NotExcited)
        .map(|b| b.formula.clone())
        .collect();
    let _ = writeln!(
        text,
        "Not excited by this log apart from the others (least squares keeps the file's values, the identified file the prior's; move more joints): {}",
        listed(&not_excited, "; ")
    );
    let weak: Vec<String> = id
        .weakly_identified()
        .iter()
        .map(|b| b.formula.clone())
        .collect();
    let _ = writeln!(
        text,
        "Weakly excited (standard deviation over 10 %; the prior has a say): {}",
        listed(&weak, "; ")
    );
    let _ = writeln!(
        text,
        "Not identifiable (the base never sees them; they keep the file's values): {}",
        id.unseen.join(", ")
    );
    let _ = writeln!(
        text,
        "Seen only in the combinations above (each split as the file splits it, or as the prior prefers): every parameter after the first in a base parameter's formula"
    );
    if !id.massless.is_empty() {
        let _ = writeln!(
            text,
            "Massless links kept massless: {}",
            id.massless.join(", ")
        );
    }
    text
}

/// The report's line on physical consistency: whether the fit needed the constraints (and how
/// many Newton steps), for a fit of the bodies alone or (`drives`) with drive terms too.
pub fn write_consistency(text: &mut String, constrained: Option<usize>, drives: bool) {
    let (impossible, possible) = match drives {
        true => (
            "an impossible body or a negative drive term; solved under the constraints",
            "every body of the fit is possible and every drive term non-negative",
        ),
        false => (
            "an impossible body; solved under the constraint",
            "every body of the fit is possible",
        ),
    };
    let _ = match constrained {
        Some(steps) => writeln!(
            text,
            "Physical consistency: the fit had {impossible} ({steps} Newton steps)"
        ),
        None => writeln!(text, "Physical consistency: {possible}"),
    };
}
