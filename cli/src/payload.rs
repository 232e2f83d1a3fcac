//! `dh payload`: the ten parameters of what the robot carries, with uncertainties, from a log
//! of the robot moving with it. From the sensor's readings: least squares on the payload
//! regressor together with the sensor's offset, then the monitor's estimator (physically
//! possible by construction; what the monitor runs online) on the readings with that offset
//! removed. From the joint torques, or both: `dh_identification::identify_payload` (the file's
//! links and drives subtracted, each channel weighed by its noise, what the channels cannot
//! see named).

use crate::identify::{source, Source};
use dh_core::{Payload, PayloadRegressor, SAMPLE_LIMITS};
use dh_identification::log::Log;
use dh_identification::{
    identify_payload_log, PayloadOptions, PayloadSource, Seen, PAYLOAD_NAMES, PAYLOAD_UNITS,
};
use dh_model::{payload_regressor, reference, Chain, Loaded};
use dh_monitor::{EstimatorConfig, PayloadEstimator};
use nalgebra::{SMatrix, SVector};
use std::fmt::Write as _;
use std::path::Path;

pub fn run(
    loaded: &Loaded,
    log: &Log,
    log_path: &Path,
    max_mass: f64,
    from: Option<Source>,
) -> Result<String, String> {
    let at_log = |e: String| format!("{}: {e}", log_path.display());
    let source = match source(log, from).map_err(at_log)? {
        Source::Sensor => return from_sensor(loaded, log, log_path, max_mass),
        Source::Torques => PayloadSource::Torques,
        Source::Both => PayloadSource::Both,
    };
    let options = PayloadOptions {
        source,
        max_mass,
        max_offset: EstimatorConfig::default().max_offset,
    };
    let found = identify_payload_log(&loaded.robot, log, &options).map_err(at_log)?;
    let mut text = String::new();
    for note in log.notes() {
        let _ = writeln!(text, "{note}");
    }
    let n = loaded.robot.dof();
    let _ = writeln!(
        text,
        "Fitted: {} (the payload is what the file's model, its links and drives, leaves of them)",
        match source {
            PayloadSource::Both =>
                format!("the sensor's fx..mz and the joint torques tau1..tau{n} together"),
            _ => format!("the joint torques tau1..tau{n}"),
        }
    );
    let channel_line = |what: &dyn Fn(&dh_identification::PayloadChannel) -> f64| -> String {
        found
            .channels
            .iter()
            .map(|c| format!("{} {:.4}", c.name, what(c)))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let _ = writeln!(
        text,
        "Noise per channel (estimated from what the fit leaves): {}",
        channel_line(&|c| c.noise)
    );
    let _ = writeln!(
        text,
        "Residual RMS per channel without the payload: {}",
        channel_line(&|c| c.rms_before)
    );
    let _ = writeln!(
        text,
        "Residual RMS per channel with it:             {}",
        channel_line(&|c| c.rms_after)
    );
    let p = found.payload.parameters();
    let deviations: [String; 10] = core::array::from_fn(|k| match found.standard_deviation[k] {
        Some(sd) => format!("+- {sd:<10.3e}"),
        None if found.unseen.contains(&PAYLOAD_NAMES[k]) => {
            "(not identifiable: no channel sees it)".to_owned()
        }
        None if found
            .parameters
            .iter()
            .any(|b| b.formula == PAYLOAD_NAMES[k] && b.seen == Seen::NotExcited) =>
        {
            "(not excited by this log)".to_owned()
        }
        None => "(seen only in a combination, below)".to_owned(),
    });
    parameters_table(&mut text, log.t.len(), &p, &deviations);
    let com = found.payload.com();
    let seen: Vec<f64> = found
        .com_standard_deviation
        .iter()
        .flatten()
        .copied()
        .collect();
    let spread = match seen.len() {
        3 => format!(
            "+- {:.1e} m per axis",
            seen.iter().fold(0.0f64, |m, v| m.max(*v))
        ),
        0 => "not identifiable".to_owned(),
        _ => {
            let blind: Vec<&str> = ["x", "y", "z"]
                .iter()
                .zip(&found.com_standard_deviation)
                .filter(|(_, sd)| sd.is_none())
                .map(|(axis, _)| *axis)
                .collect();
            format!(
                "+- {:.1e} m per axis seen; along {} not identifiable",
                seen.iter().fold(0.0f64, |m, v| m.max(*v)),
                blind.join(", ")
            )
        }
    };
    let _ = writeln!(
        text,
        "Mass {:.4} kg, centre of mass [{:.4}, {:.4}, {:.4}] m in {{N}} ({spread})",
        found.payload.mass(),
        com[0],
        com[1],
        com[2],
    );
    if let Some(offset) = found.sensor_offset {
        let _ = writeln!(
            text,
            "Sensor offset found with it: [{}]",
            offset.to_array().map(|v| format!("{v:.3}")).join(", ")
        );
    }
    let _ = writeln!(
        text,
        "Not identifiable from these channels (no reading sees them; the prior keeps them near none): {}",
        if found.unseen.is_empty() { "none".to_owned() } else { found.unseen.join(", ") }
    );
    let combinations: Vec<String> = found
        .parameters
        .iter()
        .filter(|b| b.formula.contains(' '))
        .filter(|b| !PAYLOAD_NAMES.contains(&b.formula.as_str()))
        .map(|b| {
            format!(
                "{} = {:.5} ({})",
                b.formula,
                b.identified,
                crate::identify::spread(&b.seen).trim()
            )
        })
        .collect();
    if !combinations.is_empty() {
        let _ = writeln!(
            text,
            "Seen only in combinations: {}",
            combinations.join("; ")
        );
    }
    let _ = writeln!(
        text,
        "Condition number of what the log identifies (columns scaled): {:.1}",
        found.condition_number
    );
    if found.constrained.is_some() {
        let _ = writeln!(
            text,
            "The least-squares estimate was not a possible body; the constrained one is shown."
        );
    }
    Ok(text)
}

/// The ten parameters with their deviations (or why they have none) and units.
fn parameters_table(text: &mut String, rows: usize, p: &[f64; 10], deviations: &[String; 10]) {
    let _ = writeln!(
        text,
        "Payload in {{N}} from {rows} rows (parameters about {{N}}'s origin, inertia about it):"
    );
    for k in 0..10 {
        let _ = writeln!(
            text,
            "  {:<5} {:>12.5} {} {}",
            PAYLOAD_NAMES[k], p[k], deviations[k], PAYLOAD_UNITS[k]
        );
    }
}

/// From the sensor's readings: what the monitor's estimator finds.
fn from_sensor(
    loaded: &Loaded,
    log: &Log,
    log_path: &Path,
    max_mass: f64,
) -> Result<String, String> {
    let at_log = |e: String| format!("{}: {e}", log_path.display());
    let readings = log.wrench_readings().map_err(at_log)?;
    // The rows dh identify refuses are refused here too, before any work.
    for (k, reading) in readings.iter().enumerate() {
        SAMPLE_LIMITS
            .check(&log.q[k], &log.qd[k], &log.qdd[k], reading)
            .map_err(|why| format!("{}:{}: {why}", log_path.display(), log.lines[k]))?;
    }
    let chain = Chain::new(&loaded.robot);
    // Joint least squares of the payload's parameters and the offset (16 unknowns), with a
    // weak prior on the payload, to find the offset.
    let mut normal = SMatrix::<f64, 16, 16>::zeros();
    let mut rhs = SVector::<f64, 16>::zeros();
    let mut rows = Vec::with_capacity(log.t.len());
    for (k, reading) in readings.iter().enumerate() {
        let w = reference(&chain, &log.q[k], &log.qd[k], &log.qdd[k]);
        let residual: [f64; 6] =
            core::array::from_fn(|a| reading[a] - if a < 3 { w.force[a] } else { w.moment[a - 3] });
        let y = payload_regressor(&chain, &log.q[k], &log.qd[k], &log.qdd[k]);
        let regressor = PayloadRegressor::from_fn(|r, c| y[r][c]);
        let mut row = SMatrix::<f64, 6, 16>::zeros();
        row.fixed_view_mut::<6, 10>(0, 0).copy_from(&regressor);
        row.fixed_view_mut::<6, 6>(0, 10)
            .copy_from(&SMatrix::<f64, 6, 6>::identity());
        normal += row.transpose() * row;
        rhs += row.transpose() * SVector::<f64, 6>::from(residual);
        rows.push((regressor, residual));
    }
    let scale = max_mass.max(1e-3);
    for k in 0..10 {
        normal[(k, k)] += 1e-6 / (scale * scale);
    }
    let solution = normal
        .cholesky()
        .ok_or("the log does not move the robot enough to separate the payload from the sensor's offset")?
        .solve(&rhs);
    let offset: [f64; 6] = core::array::from_fn(|a| solution[10 + a]);
    let config = EstimatorConfig {
        max_mass,
        ..EstimatorConfig::default()
    };
    let mut estimator =
        PayloadEstimator::new(config, &Payload::NONE).map_err(|e| at_log(e.to_string()))?;
    for (regressor, residual) in &rows {
        let corrected: [f64; 6] = core::array::from_fn(|a| residual[a] - offset[a]);
        estimator
            .add_sample(regressor, &dh_core::Wrench::from_array(corrected))
            .map_err(|e| at_log(e.to_string()))?;
    }
    let estimate = estimator.estimate().map_err(|e| at_log(e.to_string()))?;
    let p = estimate.payload.parameters();
    let mut text = String::new();
    for note in log.notes() {
        let _ = writeln!(text, "{note}");
    }
    let deviations = estimate
        .standard_deviation
        .map(|sd| format!("+- {sd:<10.3e}"));
    parameters_table(&mut text, log.t.len(), &p, &deviations);
    let com = estimate.payload.com();
    let _ = writeln!(
        text,
        "Mass {:.4} kg, centre of mass [{:.4}, {:.4}, {:.4}] m in {{N}} (+- {:.1e} m per axis)",
        estimate.payload.mass(),
        com[0],
        com[1],
        com[2],
        estimate
            .com_standard_deviation
            .iter()
            .fold(0.0f64, |m, v| m.max(*v))
    );
    let _ = writeln!(
        text,
        "Sensor offset found with it: [{}]",
        offset.map(|v| format!("{v:.3}")).join(", ")
    );
    if estimate.constrained {
        let _ = writeln!(
            text,
            "The least-squares estimate was not a possible body; the constrained one is shown."
        );
    }
    Ok(text)
}
