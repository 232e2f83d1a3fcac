//! `dh identify` on a log's joint torques: the links' inertial parameters and each joint's
//! drive (armature, friction), a report of the residuals per joint before and after on the
//! training part and on the held-out end, and the identified robot file (with `drive:`).

use crate::identify::{
    listed, residual_rows, spread, write_consistency, write_identified, Options,
};
use dh_identification::log::Log;
use dh_identification::{identify_torque_log, Seen, TorqueLogIdentification, TorqueOptions};
use dh_model::Loaded;
use std::fmt::Write as _;
use std::path::Path;

/// `--sigma` as one value per joint, or `None` to estimate them.
pub fn noise(sigma: &[f64], joints: usize) -> Result<Option<Vec<f64>>, String> {
    match sigma.len() {
        0 => Ok(None),
        1 => Ok(Some(vec![sigma[0]; joints])),
        k if k == joints => Ok(Some(sigma.to_vec())),
        k => Err(format!(
            "--sigma takes one value or one per joint ({joints}) when fitting torques, found {k}"
        )),
    }
}

pub fn joints(values: &[f64]) -> String {
    values
        .iter()
        .map(|v| format!("{v:9.4}"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// The drives of `robot`, one line per joint.
pub fn drives(text: &mut String, robot: &dh_model::Robot) {
    let _ = writeln!(
        text,
        "Drives identified (armature, viscous, Coulomb, smoothing, offset):"
    );
    for joint in &robot.joints {
        let d = &joint.drive;
        let f = &d.friction;
        let _ = writeln!(
            text,
            "  {:<12} {:>10.5} {:>10.5} {:>10.5} {:>8} {:>10.5}",
            joint.name, d.armature, f.viscous, f.coulomb, f.smoothing, f.offset
        );
    }
}

pub fn run(
    loaded: &Loaded,
    log: &Log,
    log_path: &Path,
    out: &Path,
    options: &Options,
) -> Result<String, String> {
    let n = loaded.robot.dof();
    if options.total_mass.is_some() {
        return Err(
            "--total-mass is for the sensor's fit: the joint torques weigh the links themselves"
                .into(),
        );
    }
    if options.plots.is_some() {
        return Err("--plots draws the sensor's residuals; it has no figures for a fit of the joint torques".into());
    }
    let sigma = match (options.sigma.is_empty(), options.sigma_torques.is_empty()) {
        (_, true) => &options.sigma,
        (true, false) => &options.sigma_torques,
        (false, false) => {
            return Err(
                "--sigma and --sigma-torques both give the torques' noise here: give one".into(),
            )
        }
    };
    let torque_options = TorqueOptions {
        noise: noise(sigma, n)?,
        ..TorqueOptions::default()
    };
    let result = identify_torque_log(&loaded.robot, log, options.held_out, &torque_options)
        .map_err(|e| format!("{}: {e}", log_path.display()))?;
    write_identified(
        loaded,
        &result.identified.robot,
        &format!(
            "the joint torques of {} ({} rows trained, {} held out)",
            log_path.display(),
            result.training_rows,
            result.held_out_rows
        ),
        out,
    )?;
    Ok(report(&result, log, out, sigma.is_empty()))
}

fn report(result: &TorqueLogIdentification, log: &Log, out: &Path, estimated: bool) -> String {
    let id = &result.identified;
    let n = id.noise.len();
    let mut text = String::new();
    let _ = writeln!(text, "Identified robot file: {}", out.display());
    let _ = writeln!(
        text,
        "Fitted: the joint torques tau1..tau{n} (links and drives)"
    );
    crate::identify::write_rows_and_notes(
        &mut text,
        result.training_rows,
        result.held_out_rows,
        log,
    );
    let header: String = (1..=n)
        .map(|i| format!("{:>10}", format!("joint{i}")))
        .collect();
    let _ = writeln!(
        text,
        "Noise per joint ({}):{}\n                               {}",
        if estimated {
            "estimated from what the fit leaves"
        } else {
            "as given"
        },
        header,
        joints(&id.noise)
    );
    let _ = writeln!(text, "Residual RMS per joint (N*m, N)  {header}");
    residual_rows(
        &mut text,
        "       ",
        [&id.rms_before, &id.rms_after, &id.rms_least_squares],
        (result.held_out_rows > 0).then_some([
            &result.held_out_before,
            &result.held_out_after,
            &result.held_out_least_squares,
        ]),
        |v: &Vec<f64>| joints(v),
    );
    drives(&mut text, &id.robot);
    let identified = id
        .parameters
        .iter()
        .filter(|p| p.standard_deviation().is_some())
        .count();
    let _ = writeln!(
        text,
        "Condition number of the identifiable subset ({identified} of {} parameters; columns scaled): {:.1}",
        id.parameters.len(),
        id.condition_number
    );
    write_consistency(&mut text, id.constrained, true);
    let _ = writeln!(
        text,
        "Parameters the joints see ({}): file, identified, least squares, standard deviation from the data",
        id.parameters.len()
    );
    for (k, b) in id.parameters.iter().enumerate() {
        let _ = writeln!(
            text,
            "  theta[{k}] = {:<60} {:>12.5} {:>12.5} {:>12.5} {}",
            b.formula,
            b.file,
            b.identified,
            b.least_squares,
            spread(&b.seen)
        );
    }
    let not_excited: Vec<String> = id
        .parameters
        .iter()
        .filter(|b| b.seen == Seen::NotExcited)
        .map(|b| b.formula.clone())
        .collect();
    let _ = writeln!(
        text,
        "Not excited by this log apart from the others (least squares keeps the file's values, the identified file the prior's; move more joints): {}",
        listed(&not_excited, "; ")
    );
    let _ = writeln!(
        text,
        "Not identifiable (no joint moves them; they keep the file's values): {}",
        id.unseen.join(", ")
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
