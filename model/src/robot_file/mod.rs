//! The robot file (`docs/robot-file.md`): read into a validated [`Robot`](crate::Robot) with
//! every problem located (`read`), written back from one (`write`, after conversion or
//! identification), and the YAML front end both stand on (`yaml`, the only module that knows
//! `serde_yaml`).

pub(crate) mod read;
mod write;
pub(crate) mod yaml;

pub use write::to_yaml;
