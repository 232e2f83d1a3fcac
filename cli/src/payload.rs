//! `dh payload`: the ten parameters of what the robot carries, with uncertainties, from a log
//! of the robot moving with it: least squares on the payload regressor together with the
//! sensor's offset, then the estimator of `dh-core` (physically possible by construction) on
//! the readings with that offset removed.

use dh_core::{Payload, PayloadRegressor, SAMPLE_LIMITS};
use dh_identification::log::Log;
use dh_model::{payload_regressor, reference, Chain, Loaded};
use dh_monitor::{EstimatorConfig, PayloadEstimator};
use nalgebra::{SMatrix, SVector};
use std::fmt::Write as _;
use std::path::Path;

pub fn run(loaded: &Loaded, log: &Log, log_path: &Path, max_mass: f64) -> Result<String, String> {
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
    let names = [
        "m", "m cx", "m cy", "m cz", "Jxx", "Jxy", "Jxz", "Jyy", "Jyz", "Jzz",
    ];
    let units = [
        "kg", "kg m", "kg m", "kg m", "kg m^2", "kg m^2", "kg m^2", "kg m^2", "kg m^2", "kg m^2",
    ];
    let mut text = String::new();
    for note in log.notes() {
        let _ = writeln!(text, "{note}");
    }
    let _ = writeln!(
        text,
        "Payload in {{N}} from {} rows (parameters about {{N}}'s origin, inertia about it):",
        log.t.len()
    );
    for k in 0..10 {
        let _ = writeln!(
            text,
            "  {:<5} {:>12.5} +- {:<10.3e} {}",
            names[k], p[k], estimate.standard_deviation[k], units[k]
        );
    }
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
