//! The algorithms on a robot, each written once over any [`Scalar`](crate::Scalar) so that the
//! same code is the f64 reference, what the runtime model evaluates and what the generator
//! records: frame math (`frames`), the robot prepared for the recursion (`chain`), the
//! Newton-Euler recursion and its regressors (`newton_euler`), joint-space dynamics
//! (`joint_space`), the drives' armature and friction (`drive`), kinematics (`kinematics`), the
//! base parameters (`base_parameters`), and one recording per generated function
//! (`recordings`).

pub mod base_parameters;
pub mod chain;
pub mod drive;
pub mod frames;
pub mod joint_space;
pub mod kinematics;
pub mod newton_euler;
pub mod recordings;
