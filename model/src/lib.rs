//! The robot model at run time, shared by the compile-time generator (`dh-codegen`) and by
//! tools that work with robots at run time (identification in `dh-identification`, conversion,
//! the `dh` command): robot files in and out, the validated model in SI units, the Newton-Euler
//! recursion written once over a scalar type (`f64` here; the generator's symbolic scalar
//! records code from the same function), each generated function's recording, kinematics and
//! the base parameters. Its dependency tree holds no proc-macro machinery.
//!
//! The robot-file format is described in `docs/robot-file.md` of the repository.

//! Folders by concern: `robot_file/` (read, write, the YAML front end), `urdf/` (the URDF
//! reader and its exact conversion), `algorithms/` (over any scalar). Beside them: the
//! validated model (`robot`, its types at the crate's root), `loading` (the one entry point
//! for robot files, URDFs and files that refer to URDFs), `reading` (what both readers share),
//! `diagnostics` (located problems), `runtime` ([`RuntimeRobot`]), `angle`, `scalar`, `dual`
//! (a scalar that carries a derivative), `random`.

mod algorithms;
pub mod angle;
pub mod diagnostics;
pub mod dual;
mod loading;
pub mod random;
mod reading;
mod robot;
pub mod robot_file;
mod runtime;
pub mod scalar;
pub mod urdf;

pub use algorithms::{
    base_parameters, chain, drive, frames, joint_space, kinematics, newton_euler, recordings,
};
pub use chain::Chain;
pub use diagnostics::FileError;
pub use dual::Dual;
pub use loading::{is_urdf, load_robot, read_text, Loaded, TextFileError};
pub use newton_euler::{
    inverse_dynamics, inverse_dynamics_with_payload, joint_torque_regressors, link_regressors,
    payload_regressor, payload_torque_regressor, reference, reference_with_payload, Dynamics,
};
pub use reading::MAX_JOINTS;
pub use robot::{
    inertia_problem, type_name_of, Capsule, Convention, Drive, FixedPose, Friction, Inertia, Joint,
    JointKind, JointLimits, Link, Robot, SensorPose, STANDARD_GRAVITY,
};
pub use robot_file::read::{
    declared_type, parse_robot, read_document, RobotFile, UrdfReference, MAX_REPORTED,
};
pub use robot_file::yaml::MAX_FILE_BYTES;
pub use runtime::{DofMismatch, RuntimeRobot};
pub use scalar::Scalar;
