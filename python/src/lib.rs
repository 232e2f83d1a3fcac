//! `dh_dynamics`, the Python module (`docs/python.md`): the runtime model of `dh-model` over
//! numpy arrays, every function of the API table (`dh_core::api`) batched over the first axis
//! in Rust with the GIL released, and identification from logs (`dh-identification`).
//!
//! - [`robot`]: the `Robot` class (loading, bundled robot files, properties, payloads);
//! - [`functions`]: its dynamics methods, one per row of the API table;
//! - [`arrays`]: numpy arguments checked and read, results made into arrays;
//! - [`identification`]: `identify` and its `Fit`;
//! - [`errors`]: the exceptions, carrying the located messages of the `dh` command.

mod arrays;
mod bundled;
mod errors;
mod functions;
mod identification;
mod report;
mod robot;

use pyo3::prelude::*;

/// Dynamics of robots described by Denavit-Hartenberg robot files or URDFs, batched over
/// numpy arrays: `Robot`, `identify`, and the exceptions `RobotFileError`, `LogError` and
/// `IdentificationError`.
#[pymodule]
fn _native(module: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = module.py();
    module.add_class::<robot::PyRobot>()?;
    module.add_class::<identification::Fit>()?;
    module.add_function(wrap_pyfunction!(identification::identify, module)?)?;
    module.add_function(wrap_pyfunction!(functions::set_threads, module)?)?;
    module.add_function(wrap_pyfunction!(functions::threads, module)?)?;
    module.add("RobotFileError", py.get_type::<errors::RobotFileError>())?;
    module.add("LogError", py.get_type::<errors::LogError>())?;
    module.add(
        "IdentificationError",
        py.get_type::<errors::IdentificationError>(),
    )?;
    module.add(
        "BUNDLED_ROBOTS",
        bundled::BUNDLED
            .iter()
            .map(|(name, _)| *name)
            .collect::<Vec<_>>(),
    )?;
    Ok(())
}
