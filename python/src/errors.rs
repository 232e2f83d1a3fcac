//! The module's exceptions: each a `ValueError`, its message the `dh` command's own
//! (`file:line:column: key.path: what is wrong`), with the parts as attributes.

use dh_identification::log::LogError as LogProblem;
use dh_model::FileError;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

pyo3::create_exception!(
    dh_dynamics,
    RobotFileError,
    PyValueError,
    "A robot file or URDF that cannot be read or is not valid. The message has one line per \
     problem, `file:line:column: key.path: what is wrong`, as `dh check` prints them; \
     `file` is the file as given and `lines` the problems, one string each."
);

pyo3::create_exception!(
    dh_dynamics,
    LogError,
    PyValueError,
    "A log that cannot be read or used (`file:line: what is wrong`, as `dh identify` prints \
     it); `file`, `line` (None where no row is to blame; for arrays, the row's index) and \
     `message` are its parts."
);

pyo3::create_exception!(
    dh_dynamics,
    IdentificationError,
    PyValueError,
    "An identification that cannot run: its settings, or what the log leaves unidentifiable."
);

/// A robot file's problems as a `RobotFileError`.
pub fn robot_file_error(py: Python<'_>, error: &FileError) -> PyErr {
    let err = RobotFileError::new_err(error.to_string());
    let value = err.value(py);
    // Setting attributes on a fresh exception instance cannot fail.
    let _ = value.setattr("file", error.file.clone());
    let _ = value.setattr("lines", error.lines());
    err
}

/// A log's problem as a `LogError`.
pub fn log_error(py: Python<'_>, error: &LogProblem) -> PyErr {
    let err = LogError::new_err(error.to_string());
    let value = err.value(py);
    let _ = value.setattr("file", error.file.clone());
    let _ = value.setattr("line", error.line);
    let _ = value.setattr("message", error.message.clone());
    err
}
