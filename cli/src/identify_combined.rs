//! `dh identify` on a log with both the sensor's readings and the joint torques: one parameter
//! vector explaining both (the links seen by both, the drives by the joints, the offset by the
//! base), a report of the residuals per axis and per joint before and after on the training
//! part and on the held-out end, what only the two together identify, and the identified robot
//! file (with `drive:`).

use crate::identify::{
    axes, listed, noise, residual_rows, spread, write_consistency, write_identified, Options,
};
use crate::identify_torques::{drives, joints};
use dh_identification::log::Log;
use dh_identification::{identify_combined_log, CombinedLogIdentification, CombinedOptions, Seen};
use dh_model::Loaded;
use std::fmt::Write as _;
use std::path::Path;

pub fn run(
    loaded: &Loaded,
    log: &Log,
    log_path: &Path,
    out: &Path,
    options: &Options,
) -> Result<String, String> {
    let n = loaded.robot.dof();
    if options.plots.is_some() {
        return Err(
            "--plots draws the sensor fit's figures; it has none for a fit of both (use --from sensor for them)"
                .into(),
        );
    }
    let combined = CombinedOptions {
        sensor_noise: noise(&options.sigma)?,
        torque_noise: crate::identify_torques::noise(&options.sigma_torques, n)?,
        total_mass: options.total_mass,
        ..CombinedOptions::default()
    };
    combined.validate(n)?;
    let result = identify_combined_log(&loaded.robot, log, options.held_out, &combined)
        .map_err(|e| format!("{}: {e}", log_path.display()))?;
    write_identified(
        loaded,
        &result.identified.robot,
        &format!(
            "the sensor's readings and the joint torques of {} ({} rows trained, {} held out)",
            log_path.display(),
            result.training_rows,
            result.held_out_rows
        ),
        out,
    )?;
    let estimated = (options.sigma.is_empty(), options.sigma_torques.is_empty());
    Ok(report(&result, log, out, estimated))
}

fn how(estimated: bool) -> &'static str {
    if estimated {
        "estimated from what the fit leaves"
    } else {
        "as given"
    }
}

fn report(
    result: &CombinedLogIdentification,
    log: &Log,
    out: &Path,
    estimated: (bool, bool),
) -> String {
    let id = &result.identified;
    let n = id.torque_noise.len();
    let mut text = String::new();
    let _ = writeln!(text, "Identified robot file: {}", out.display());
    let _ = writeln!(
        text,
        "Fitted: the sensor's fx..mz and the joint torques tau1..tau{n} together (one parameter vector: the links seen by both, the drives by the joints, the offset by the base)"
    );
    crate::identify::write_rows_and_notes(
        &mut text,
        result.training_rows,
        result.held_out_rows,
        log,
    );
    let _ = writeln!(
        text,
        "Noise per axis ({}): {}",
        how(estimated.0),
        axes(&id.sensor_noise)
    );
    let header: String = (1..=n)
        .map(|i| format!("{:>10}", format!("joint{i}")))
        .collect();
    let _ = writeln!(
        text,
        "Noise per joint ({}):{}\n                               {}",
        how(estimated.1),
        header,
        joints(&id.torque_noise)
    );
    let held = result.held_out_rows > 0;
    let _ = writeln!(
        text,
        "Residual RMS per axis (N, N*m)        fx        fy        fz        mx        my        mz"
    );
    let sensor = &result.held_out_sensor;
    residual_rows(
        &mut text,
        "  ",
        [
            &id.sensor_rms_before,
            &id.sensor_rms_after,
            &id.sensor_rms_least_squares,
        ],
        held.then_some([&sensor[0], &sensor[1], &sensor[2]]),
        axes,
    );
    let _ = writeln!(text, "Residual RMS per joint (N*m, N)  {header}");
    let torques = &result.held_out_torques;
    residual_rows(
        &mut text,
        "       ",
        [
            &id.torque_rms_before,
            &id.torque_rms_after,
            &id.torque_rms_least_squares,
        ],
        held.then_some([&torques[0], &torques[1], &torques[2]]),
        |v: &Vec<f64>| joints(v),
    );
    let _ = writeln!(
        text,
        "Sensor offset: {}",
        axes(&id.sensor_offset.to_array())
    );
    drives(&mut text, &id.robot);
    let identified = id
        .parameters
        .iter()
        .filter(|p| p.standard_deviation().is_some())
        .count();
    let _ = writeln!(
        text,
        "Condition number of the identifiable subset ({identified} of {} parameters, with the offsets; columns scaled): {:.1}",
        id.parameters.len(),
        id.condition_number
    );
    write_consistency(&mut text, id.constrained, true);
    let _ = writeln!(
        text,
        "Parameters both see ({}): file, identified, least squares, standard deviation from the data, which source alone would fix it",
        id.parameters.len()
    );
    for (k, b) in id.parameters.iter().enumerate() {
        // The Coulomb frictions, after the combinations, only the joints see.
        let alone = match id.alone.get(k) {
            _ if matches!(b.seen, Seen::Confounded { .. }) => "neither (an offset hides it)",
            Some(a) if a.sensor && a.torques => "either alone",
            Some(a) if a.sensor => "the sensor alone",
            Some(a) if a.torques => "the torques alone",
            Some(_) => "only both",
            None => "the torques alone",
        };
        let _ = writeln!(
            text,
            "  theta[{k}] = {:<60} {:>12.5} {:>12.5} {:>12.5} {}  {alone}",
            b.formula,
            b.file,
            b.identified,
            b.least_squares,
            spread(&b.seen)
        );
    }
    let _ = writeln!(
        text,
        "Confounded with the sensor offset (no log of these two sources can separate them):\n  {}",
        listed(&id.confounded(), "\n  ")
    );
    let both: Vec<String> = id
        .only_with_both()
        .iter()
        .map(|b| b.formula.clone())
        .collect();
    let _ = writeln!(
        text,
        "Identified only with both (neither the sensor's readings nor the joint torques alone fix them): {}",
        listed(&both, "; ")
    );
    let not_excited: Vec<String> = id
        .parameters
        .iter()
        .filter(|b| b.seen == Seen::NotExcited)
        .map(|b| b.formula.clone())
        .collect();
    let _ = writeln!(
        text,
        "Not excited by this log apart from the others (least squares keeps the file's values, the identified file the prior's, a drive term the file's; move more joints): {}",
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
        "Not identifiable (neither source sees them; they keep the file's values): {}",
        listed(&id.unseen, ", ")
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
