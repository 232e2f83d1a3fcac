//! Everything behind `dh_robot!`: robot file -> validated model -> symbolic Newton-Euler ->
//! simplified expression graph -> Rust tokens. Ordinary library code, testable without the
//! macro.

pub mod angle;
pub mod description;
pub mod diagnostics;
pub mod model;
pub mod yaml;

pub use description::parse_robot;
pub use diagnostics::FileError;
pub use model::Robot;
pub mod newton_euler;
pub mod scalar;
pub mod symbolic;

pub use newton_euler::{inverse_dynamics, Chain, Dynamics};
pub mod emit;

pub use emit::{generate, op_counts, pretty, Function, OpCount, Source};
pub mod expand;
pub mod identification;
pub mod kinematics;
pub mod robot_file;
