//! The report of a fit as a dict: what `dh identify` prints, as values (plain lists and
//! numbers, JSON-serialisable) rather than text.

use dh_identification::log::{Derivatives, Log};
use dh_identification::{IdentifiedBase, LogIdentification, Seen, TorqueLogIdentification};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// How the log's derivatives came about.
fn derivatives(log: &Log) -> &'static str {
    match log.estimated {
        Derivatives::Logged => "logged",
        Derivatives::Acceleration => "qdd estimated from qd",
        Derivatives::Both => "qd and qdd estimated from q",
    }
}

/// `{"file": .., "identified": .., "least_squares": ..}` of three models' residuals.
fn models<'py, V: IntoPyObject<'py> + Clone>(
    py: Python<'py>,
    [file, identified, least_squares]: [&V; 3],
) -> PyResult<Bound<'py, PyDict>> {
    let dict = PyDict::new(py);
    dict.set_item("file", file.clone())?;
    dict.set_item("identified", identified.clone())?;
    dict.set_item("least_squares", least_squares.clone())?;
    Ok(dict)
}

/// The residual RMS on the training rows and, where some were held out, on those.
fn residuals<'py, V: IntoPyObject<'py> + Clone>(
    py: Python<'py>,
    training: [&V; 3],
    held_out: Option<[&V; 3]>,
) -> PyResult<Bound<'py, PyDict>> {
    let dict = PyDict::new(py);
    dict.set_item("training", models(py, training)?)?;
    match held_out {
        Some(held_out) => dict.set_item("held_out", models(py, held_out)?)?,
        None => dict.set_item("held_out", py.None())?,
    }
    Ok(dict)
}

/// Each parameter: its formula, values, standard deviation (None where the data do not fix
/// it) and what the data say of it.
fn parameters<'py>(
    py: Python<'py>,
    parameters: &[IdentifiedBase],
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    (parameters.iter())
        .map(|b| {
            let dict = PyDict::new(py);
            dict.set_item("formula", &b.formula)?;
            dict.set_item("file", b.file)?;
            dict.set_item("identified", b.identified)?;
            dict.set_item("least_squares", b.least_squares)?;
            dict.set_item("standard_deviation", b.standard_deviation())?;
            let seen = match b.seen {
                Seen::Identified { .. } => "identified",
                Seen::Confounded { .. } => "confounded",
                Seen::NotExcited => "not excited",
            };
            dict.set_item("seen", seen)?;
            Ok(dict)
        })
        .collect()
}

fn not_excited(parameters: &[IdentifiedBase]) -> Vec<String> {
    (parameters.iter())
        .filter(|b| b.seen == Seen::NotExcited)
        .map(|b| b.formula.clone())
        .collect()
}

/// What both fits report of the log and the rows.
fn common(
    dict: &Bound<'_, PyDict>,
    log: &Log,
    rows: (usize, usize),
    noise_estimated: bool,
) -> PyResult<()> {
    dict.set_item("training_rows", rows.0)?;
    dict.set_item("held_out_rows", rows.1)?;
    dict.set_item("derivatives", derivatives(log))?;
    dict.set_item("notes", log.notes())?;
    dict.set_item("noise_estimated", noise_estimated)?;
    Ok(())
}

/// The sensor's fit: `dh identify`'s report of the base parameters and the offset.
pub fn sensor_report(
    dict: &Bound<'_, PyDict>,
    result: &LogIdentification,
    log: &Log,
    noise_estimated: bool,
) -> PyResult<()> {
    let py = dict.py();
    let id = &result.identified;
    dict.set_item("source", "sensor")?;
    common(
        dict,
        log,
        (result.training_rows, result.held_out_rows),
        noise_estimated,
    )?;
    dict.set_item("noise", id.noise.to_vec())?;
    dict.set_item(
        "residual_rms",
        residuals(
            py,
            [
                &result.training_before.to_vec(),
                &result.training_after.to_vec(),
                &id.rms_least_squares.to_vec(),
            ],
            (result.held_out_rows > 0).then_some([
                &result.held_out_before.to_vec(),
                &result.held_out_after.to_vec(),
                &result.held_out_least_squares.to_vec(),
            ]),
        )?,
    )?;
    dict.set_item("sensor_offset", id.sensor_offset.to_array().to_vec())?;
    dict.set_item("condition_number", id.condition_number)?;
    dict.set_item("identified_count", id.base.len() - id.held().count())?;
    dict.set_item("constrained_steps", id.constrained)?;
    dict.set_item("base_parameters", parameters(py, &id.base)?)?;
    dict.set_item("confounded", id.confounded())?;
    dict.set_item("not_excited", not_excited(&id.base))?;
    let weak: Vec<String> = (id.weakly_identified().iter())
        .map(|b| b.formula.clone())
        .collect();
    dict.set_item("weakly_identified", weak)?;
    dict.set_item("unseen", id.unseen.clone())?;
    dict.set_item("massless", id.massless.clone())?;
    Ok(())
}

/// The joint torques' fit: `dh identify --from torques`'s report, with the drives.
pub fn torque_report(
    dict: &Bound<'_, PyDict>,
    result: &TorqueLogIdentification,
    log: &Log,
    noise_estimated: bool,
) -> PyResult<()> {
    let py = dict.py();
    let id = &result.identified;
    dict.set_item("source", "torques")?;
    common(
        dict,
        log,
        (result.training_rows, result.held_out_rows),
        noise_estimated,
    )?;
    dict.set_item("noise", id.noise.clone())?;
    dict.set_item(
        "residual_rms",
        residuals(
            py,
            [&id.rms_before, &id.rms_after, &id.rms_least_squares],
            (result.held_out_rows > 0).then_some([
                &result.held_out_before,
                &result.held_out_after,
                &result.held_out_least_squares,
            ]),
        )?,
    )?;
    let drives = (id.robot.joints.iter())
        .map(|joint| {
            let (d, f) = (&joint.drive, &joint.drive.friction);
            let drive = PyDict::new(py);
            drive.set_item("joint", &joint.name)?;
            drive.set_item("armature", d.armature)?;
            drive.set_item("viscous", f.viscous)?;
            drive.set_item("coulomb", f.coulomb)?;
            drive.set_item("smoothing", f.smoothing)?;
            drive.set_item("offset", f.offset)?;
            Ok(drive)
        })
        .collect::<PyResult<Vec<_>>>()?;
    dict.set_item("drives", drives)?;
    dict.set_item("condition_number", id.condition_number)?;
    let identified = (id.parameters.iter())
        .filter(|p| p.standard_deviation().is_some())
        .count();
    dict.set_item("identified_count", identified)?;
    dict.set_item("constrained_steps", id.constrained)?;
    dict.set_item("parameters", parameters(py, &id.parameters)?)?;
    dict.set_item("not_excited", not_excited(&id.parameters))?;
    dict.set_item("unseen", id.unseen.clone())?;
    dict.set_item("massless", id.massless.clone())?;
    Ok(())
}
