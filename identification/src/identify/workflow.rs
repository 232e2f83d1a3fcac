//! Identification from a robot's log, as `dh identify` runs it: the log's first part trains,
//! its last part (never seen by the fit) tells how well the identified model predicts; both
//! parts report the residual before (the file's model, the offset fitted alone on the
//! training part), after (the identified model and offset), and that of plain least squares
//! on the same rows (what the constraints and the prior cost, or save).

use super::{identify, prediction_rms, Identified, IdentifyOptions, Sample};
use crate::log::Log;
use dh_core::Wrench;
use dh_model::chain::Chain;
use dh_model::newton_euler::reference;
use dh_model::Robot;

/// How a log is split and weighed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LogIdentificationConfig {
    /// The fraction of the log, at its end, held out of the fit (0 to 0.9).
    pub held_out: f64,
    pub options: IdentifyOptions,
}

impl Default for LogIdentificationConfig {
    fn default() -> Self {
        LogIdentificationConfig {
            held_out: 0.25,
            options: IdentifyOptions::default(),
        }
    }
}

/// The identification of a log and its residuals (RMS per axis, `[fx, fy, fz, mx, my, mz]`).
#[derive(Clone, Debug)]
pub struct LogIdentification {
    pub identified: Identified,
    pub training_rows: usize,
    pub held_out_rows: usize,
    pub training_before: [f64; 6],
    pub training_after: [f64; 6],
    pub held_out_before: [f64; 6],
    pub held_out_after: [f64; 6],
    pub held_out_least_squares: [f64; 6],
}

/// `raw - offset - base_wrench` of `robot` at rows `range` of the log, `[fx, fy, fz, mx, my,
/// mz]` per row; an error if the log has no sensor readings.
pub fn residuals(
    robot: &Robot,
    offset: &Wrench,
    log: &Log,
    range: std::ops::Range<usize>,
) -> Result<Vec<[f64; 6]>, String> {
    let readings = log.wrench_readings()?;
    let chain = Chain::new(robot);
    Ok(range
        .map(|k| {
            let w = reference(&chain, &log.q[k], &log.qd[k], &log.qdd[k]);
            let predicted = Wrench::new(w.force, w.moment) + *offset;
            (Wrench::from_array(readings[k]) - predicted).to_array()
        })
        .collect())
}

/// RMS per axis of [`residuals`].
pub fn residual_rms(
    robot: &Robot,
    offset: &Wrench,
    log: &Log,
    range: std::ops::Range<usize>,
) -> Result<[f64; 6], String> {
    let rows = residuals(robot, offset, log, range)?;
    let count = rows.len().max(1) as f64;
    let mut sum = [0.0; 6];
    for row in &rows {
        for (s, e) in sum.iter_mut().zip(row) {
            *s += e * e;
        }
    }
    Ok(sum.map(|s| (s / count).sqrt()))
}

/// Identifies `robot` from the training part of `log` and reports both parts.
pub fn identify_log(
    robot: &Robot,
    log: &Log,
    config: &LogIdentificationConfig,
) -> Result<LogIdentification, String> {
    let rows = log.t.len();
    let training = training_rows(rows, config.held_out)?;
    let readings = log.wrench_readings()?;
    let sample = |k: usize| Sample {
        q: &log.q[k],
        qd: &log.qd[k],
        qdd: &log.qdd[k],
        wrench: Wrench::from_array(readings[k]),
    };
    let identified =
        identify(robot, (0..training).map(sample), &config.options).map_err(|e| line_of(e, log))?;
    let (held_out_before, held_out_after, held_out_least_squares) = if training < rows {
        let fits = [
            &identified.file_fit(),
            &identified.fit(),
            &identified.least_squares,
        ];
        let rms = prediction_rms(robot, (training..rows).map(sample), &fits)?;
        (rms[0], rms[1], rms[2])
    } else {
        ([0.0; 6], [0.0; 6], [0.0; 6])
    };
    Ok(LogIdentification {
        // The fit's own factors give the training part's residuals.
        training_before: identified.rms_before,
        training_after: identified.rms_after,
        held_out_before,
        held_out_after,
        held_out_least_squares,
        training_rows: training,
        held_out_rows: rows - training,
        identified,
    })
}

/// Sample indices are rows of the log: an error about a sample names the file line instead.
pub(super) fn line_of(e: String, log: &Log) -> String {
    match e
        .strip_prefix("sample ")
        .and_then(|rest| rest.split_once(':'))
    {
        Some((index, what)) => match index.parse::<usize>() {
            Ok(i) if i < log.lines.len() => format!("line {}:{what}", log.lines[i]),
            _ => e,
        },
        None => e,
    }
}

/// The number of training rows of a log of `rows` with the fraction `held_out` (0 to 0.9) at
/// its end held out: at least one.
pub(super) fn training_rows(rows: usize, held_out: f64) -> Result<usize, String> {
    if !(0.0..=0.9).contains(&held_out) {
        return Err(format!(
            "the held-out fraction must be within 0 and 0.9, found {held_out}"
        ));
    }
    Ok((((rows as f64) * (1.0 - held_out)).round() as usize).clamp(1, rows))
}
