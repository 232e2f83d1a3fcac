//! `dh_dynamics.identify`: `dh identify` from Python. A log (a CSV file, or its columns as
//! arrays) read with the same checks, the sensor's or the joint torques' fit of
//! `dh-identification`, and the result as a `Fit`: the report as a dict, the identified robot
//! file's text and the identified robot.

use crate::arrays::{float_array, shape_text, Rows};
use crate::errors::{log_error, IdentificationError};
use crate::report::{sensor_report, torque_report};
use crate::robot::PyRobot;
use dh_identification::log::{
    log_from_columns, read_log, DerivativeFilter, Log, LogColumns, LogError as LogProblem,
    MAX_LOG_BYTES,
};
use dh_identification::{
    identify_log, identify_torque_log, IdentifyOptions, LogIdentification, LogIdentificationConfig,
    Prior, TorqueLogIdentification, TorqueOptions,
};
use dh_model::robot_file::to_yaml;
use dh_model::{read_text, Robot};
use numpy::PyUntypedArrayMethods;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyMapping};
use std::path::PathBuf;

/// The result of `identify`.
#[pyclass(name = "Fit", module = "dh_dynamics", frozen)]
pub struct Fit {
    /// The report of `dh identify` as a dict (JSON-serialisable): rows, residuals before and
    /// after, the parameters with their standard deviations, what the log could not tell.
    #[pyo3(get)]
    report: Py<PyDict>,
    /// The identified robot file's text (YAML), as `dh identify --out` writes it.
    #[pyo3(get)]
    robot_file: String,
    /// The identified robot.
    #[pyo3(get)]
    robot: Py<PyRobot>,
    /// What was fitted: `"sensor"` or `"torques"`.
    #[pyo3(get)]
    source: String,
}

#[pymethods]
impl Fit {
    fn __repr__(&self) -> String {
        format!(
            "Fit(source='{}', robot={})",
            self.source,
            self.robot.get().__repr__()
        )
    }
}

/// What a fit reads: the sensor's readings or the joint torques.
#[derive(Clone, Copy, PartialEq)]
enum Source {
    Sensor,
    Torques,
}

/// As asked, or what the log has; a log with both must choose (as `dh identify --from`).
fn source(log: &Log, asked: Option<&str>) -> Result<Source, String> {
    match (asked, log.wrench.is_some(), log.tau.is_some()) {
        (Some("sensor"), _, _) => Ok(Source::Sensor),
        (Some("torques"), _, _) => Ok(Source::Torques),
        (Some(other), _, _) => Err(format!(
            "source must be \"sensor\" or \"torques\", found {other:?}"
        )),
        (None, true, true) => Err(
            "the log has both the sensor's fx..mz and the joint torques: choose what to fit with \
             source=\"sensor\" or source=\"torques\" (one fit of both is not implemented)"
                .into(),
        ),
        (None, false, true) => Ok(Source::Torques),
        (None, _, false) => Ok(Source::Sensor),
    }
}

/// `sigma` for the sensor's fit: one value for every axis, two (forces, moments) or six.
fn sensor_noise(sigma: &[f64]) -> Result<Option<[f64; 6]>, String> {
    match *sigma {
        [] => Ok(None),
        [all] => Ok(Some([all; 6])),
        [force, moment] => Ok(Some([force, force, force, moment, moment, moment])),
        [fx, fy, fz, mx, my, mz] => Ok(Some([fx, fy, fz, mx, my, mz])),
        _ => Err(format!(
            "sigma takes one value, two (forces, moments) or six (fx..mz) for the sensor's fit, \
             found {}",
            sigma.len()
        )),
    }
}

/// `sigma` for the torques' fit: one value for every joint or one per joint.
fn torque_noise(sigma: &[f64], joints: usize) -> Result<Option<Vec<f64>>, String> {
    match sigma.len() {
        0 => Ok(None),
        1 => Ok(Some(vec![sigma[0]; joints])),
        k if k == joints => Ok(Some(sigma.to_vec())),
        k => Err(format!(
            "sigma takes one value or one per joint ({joints}) for the torques' fit, found {k}"
        )),
    }
}

/// Where the log comes from.
enum LogSource {
    File(PathBuf),
    Columns(LogColumns),
}

const COLUMN_KEYS: [&str; 6] = ["t", "q", "qd", "qdd", "wrench", "tau"];

/// A log's columns from a mapping of arrays: `t` (k,), `q`, `qd`, `qdd`, `tau` (k, N),
/// `wrench` (k, 6). Values are checked by the log reader (as `LogError`), shapes here.
fn columns(mapping: &Bound<'_, PyMapping>, dof: usize) -> PyResult<LogColumns> {
    for key in mapping.keys()?.iter() {
        let key: String = key.extract()?;
        if !COLUMN_KEYS.contains(&key.as_str()) {
            return Err(PyValueError::new_err(format!(
                "log: unknown key `{key}`; a log's arrays are {}",
                COLUMN_KEYS.join(", ")
            )));
        }
    }
    let get = |key: &str| -> PyResult<Option<Bound<'_, PyAny>>> {
        match mapping.contains(key)? {
            true => Ok(Some(mapping.get_item(key)?)),
            false => Ok(None),
        }
    };
    let Some(t) = get("t")? else {
        return Err(PyValueError::new_err(
            "log: the arrays need `t` (the time stamps, s)",
        ));
    };
    let t = float_array(&t, "t")?;
    if t.ndim() != 1 {
        return Err(PyValueError::new_err(format!(
            "t: expected shape (k,), got {}",
            shape_text(t.shape())
        )));
    }
    let rows = t.len();
    let matrix = |key: &'static str, width: usize, what: &str| -> PyResult<Option<Vec<Vec<f64>>>> {
        let Some(value) = get(key)? else {
            return Ok(None);
        };
        let array = Rows::read_unchecked(&value, key, width, what)?;
        if array.batch != Some(rows) {
            return Err(PyValueError::new_err(format!(
                "{key}: expected shape ({rows}, {width}) (a row per time stamp of t), got {}",
                shape_text(&array.shape())
            )));
        }
        Ok(Some(
            array.values().chunks(width).map(<[f64]>::to_vec).collect(),
        ))
    };
    let Some(q) = matrix("q", dof, "one per joint")? else {
        return Err(PyValueError::new_err(
            "log: the arrays need `q` (the joint positions, (k, N))",
        ));
    };
    Ok(LogColumns {
        t: t.as_array().iter().copied().collect(),
        q,
        qd: matrix("qd", dof, "one per joint")?,
        qdd: matrix("qdd", dof, "one per joint")?,
        wrench: matrix("wrench", 6, "fx, fy, fz, mx, my, mz")?.map(|rows| {
            rows.iter()
                .map(|w| core::array::from_fn(|a| w[a]))
                .collect()
        }),
        tau: matrix("tau", dof, "one per joint")?,
    })
}

/// The settings of a fit, as given.
struct Settings {
    source: Option<String>,
    held_out: f64,
    sigma: Vec<f64>,
    total_mass: Option<f64>,
    cutoff: f64,
}

/// A fit's result, from the sensor or the torques.
enum Fitted {
    Sensor(Box<LogIdentification>),
    Torques(Box<TorqueLogIdentification>),
}

/// What a fit produced, before it becomes Python objects.
struct Outcome {
    robot: Robot,
    robot_file: String,
    fitted: Fitted,
    log: Log,
    noise_estimated: bool,
}

impl Outcome {
    fn source(&self) -> &'static str {
        match self.fitted {
            Fitted::Sensor(_) => "sensor",
            Fitted::Torques(_) => "torques",
        }
    }

    /// `dh identify`'s report, as a dict.
    fn report<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let dict = PyDict::new(py);
        match &self.fitted {
            Fitted::Sensor(result) => {
                sensor_report(&dict, result, &self.log, self.noise_estimated)?
            }
            Fitted::Torques(result) => {
                torque_report(&dict, result, &self.log, self.noise_estimated)?
            }
        }
        Ok(dict)
    }
}

enum Failure {
    Log(LogProblem),
    Identification(String),
}

/// Reads the log and runs the fit, all in Rust (the GIL released).
fn run(robot: &Robot, log: LogSource, settings: &Settings) -> Result<Outcome, Failure> {
    let filter = DerivativeFilter {
        cutoff_hz: settings.cutoff,
    };
    let (shown, log) = match log {
        LogSource::File(path) => {
            let shown = path.to_string_lossy().into_owned();
            let text = read_text(&path, MAX_LOG_BYTES).map_err(|e| {
                Failure::Log(LogProblem {
                    file: shown.clone(),
                    line: None,
                    message: format!("cannot read the log: {e}"),
                })
            })?;
            let log = read_log(&shown, &text, robot.dof(), &filter).map_err(Failure::Log)?;
            (shown, log)
        }
        LogSource::Columns(columns) => {
            let shown = "<arrays>".to_owned();
            let log =
                log_from_columns(&shown, columns, robot.dof(), &filter).map_err(Failure::Log)?;
            (shown, log)
        }
    };
    let located = |e: String| Failure::Identification(format!("{shown}: {e}"));
    let identified_name = format!("{}_identified", robot.name);
    match source(&log, settings.source.as_deref()).map_err(located)? {
        Source::Sensor => {
            let config = LogIdentificationConfig {
                held_out: settings.held_out,
                options: IdentifyOptions {
                    prior: Prior::default(),
                    noise: sensor_noise(&settings.sigma).map_err(Failure::Identification)?,
                    total_mass: settings.total_mass,
                },
            };
            config.options.validate().map_err(Failure::Identification)?;
            let result = identify_log(robot, &log, &config).map_err(located)?;
            let robot_file = to_yaml(
                &result.identified.robot,
                &identified_name,
                &format!(
                    "identified by `dh_dynamics.identify` from {shown} ({} rows trained, {} held out)",
                    result.training_rows, result.held_out_rows
                ),
            );
            Ok(Outcome {
                robot: result.identified.robot.clone(),
                robot_file,
                fitted: Fitted::Sensor(Box::new(result)),
                log,
                noise_estimated: settings.sigma.is_empty(),
            })
        }
        Source::Torques => {
            if settings.total_mass.is_some() {
                return Err(Failure::Identification(
                    "total_mass is for the sensor's fit: the joint torques weigh the links \
                     themselves"
                        .into(),
                ));
            }
            let options = TorqueOptions {
                noise: torque_noise(&settings.sigma, robot.dof())
                    .map_err(Failure::Identification)?,
                ..TorqueOptions::default()
            };
            let result =
                identify_torque_log(robot, &log, settings.held_out, &options).map_err(located)?;
            let robot_file = to_yaml(
                &result.identified.robot,
                &identified_name,
                &format!(
                    "identified by `dh_dynamics.identify` from the joint torques of {shown} ({} rows trained, {} held out)",
                    result.training_rows, result.held_out_rows
                ),
            );
            Ok(Outcome {
                robot: result.identified.robot.clone(),
                robot_file,
                fitted: Fitted::Torques(Box::new(result)),
                log,
                noise_estimated: settings.sigma.is_empty(),
            })
        }
    }
}

/// Identifies the robot's inertial parameters (and the sensor's offset, or from joint
/// torques the drives' armature and friction) from a log, as `dh identify` does.
///
/// `log` is a CSV file's path (columns t, q1..qN, the sensor's fx..mz and/or tau1..tauN,
/// optionally qd1..qdN, qdd1..qddN; `docs/identification.md`) or a mapping of arrays: `t`
/// (k,), `q` (k, N), optionally `qd`, `qdd` (k, N), and `wrench` (k, 6) and/or `tau` (k, N).
/// Missing derivatives are estimated from q by a zero-phase filter of `cutoff` Hz.
///
/// `source` chooses `"sensor"` or `"torques"` where the log has both; `held_out` is the
/// fraction at the log's end kept out of the fit to test it; `sigma` the noise (sensor: one,
/// two or six values; torques: one or one per joint; default estimated); `total_mass` the
/// weighed mass, kg (sensor only).
///
/// Raises `LogError` for a log that cannot be read (with its file and line; for arrays the
/// row's index) and `IdentificationError` for settings or a fit that cannot run.
// The keywords of `dh identify`'s options, each an argument.
#[allow(clippy::too_many_arguments)]
#[pyfunction]
#[pyo3(signature = (robot, log, *, source = None, held_out = 0.25, sigma = None, total_mass = None, cutoff = 20.0))]
pub fn identify(
    py: Python<'_>,
    robot: &PyRobot,
    log: &Bound<'_, PyAny>,
    source: Option<String>,
    held_out: f64,
    sigma: Option<Vec<f64>>,
    total_mass: Option<f64>,
    cutoff: f64,
) -> PyResult<Fit> {
    if robot.payload.is_some() {
        return Err(IdentificationError::new_err(
            "the robot carries a payload (with_payload): identification fits the robot's own \
             links; pass the robot without it",
        ));
    }
    let log = match log.cast::<PyMapping>() {
        Ok(mapping) => LogSource::Columns(columns(mapping, robot.robot.dof())?),
        Err(_) => LogSource::File(log.extract::<PathBuf>().map_err(|_| {
            PyValueError::new_err(
                "log: expected a CSV file's path or a mapping of arrays (t, q, ...)",
            )
        })?),
    };
    let settings = Settings {
        source,
        held_out,
        sigma: sigma.unwrap_or_default(),
        total_mass,
        cutoff,
    };
    let model = robot.model();
    let outcome = py
        .detach(|| run(model, log, &settings))
        .map_err(|e| match e {
            Failure::Log(problem) => log_error(py, &problem),
            Failure::Identification(message) => IdentificationError::new_err(message),
        })?;
    let source = outcome.source();
    Ok(Fit {
        report: outcome.report(py)?.unbind(),
        robot_file: outcome.robot_file,
        robot: Py::new(
            py,
            PyRobot::from_robot(outcome.robot, format!("identify ({source})")),
        )?,
        source: source.to_owned(),
    })
}
