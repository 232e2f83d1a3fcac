//! The robot model at run time, shared by the compile-time generator (`dh-codegen`) and by
//! tools that work with robots at run time (identification in `dh-identification`, conversion,
//! the `dh` command): robot files in and out, the validated model in SI units, the Newton-Euler
//! recursion written once over a scalar type (`f64` here; the generator's symbolic scalar
//! records code from the same function), each generated function's recording, kinematics and
//! the base parameters. Its dependency tree holds no proc-macro machinery.
//!
//! The robot-file format is described in `docs/robot-file.md` of the repository.

pub mod angle;
pub mod base_parameters;
pub mod chain;
mod description;
pub mod diagnostics;
pub mod frames;
pub mod joint_space;
pub mod kinematics;
mod loading;
pub mod model;
pub mod newton_euler;
pub mod random;
pub mod recordings;
pub mod robot_file;
mod runtime;
pub mod scalar;
pub mod urdf;
mod yaml;

pub use chain::Chain;
pub use description::{
    check_size, declared_type, parse_robot, read_document, RobotFile, UrdfReference, MAX_REPORTED,
};
pub use diagnostics::FileError;
pub use loading::{is_urdf, load_robot, Loaded};
pub use model::Robot;
pub use newton_euler::{
    inverse_dynamics, inverse_dynamics_with_payload, link_regressors, payload_regressor, reference,
    reference_with_payload, Dynamics,
};
pub use runtime::{DofMismatch, RuntimeRobot};
pub use scalar::Scalar;
