//! The `no_std` layer that everything else stands on: the generated API's table, the trait
//! that generated robot types and runtime models implement, the value types they exchange,
//! and what generated code calls at run time. In the pipeline (`docs/architecture.md`), it is
//! below both the model (`dh-model`) and the generated code; users reach all of it through the
//! `dh-dynamics` facade.
//!
//! - The API: [`api`] (the table of generated functions, and the trait's [defaults]), the
//!   [`RobotDynamics`] trait, [`ldl`] (the one LDL^T solve).
//! - Values: [`Wrench`] and [`Axis`], [`Momentum`], [`Payload`], [`Pose`], [`Capsule`] and segment
//!   distances, [`JointAxis`], [`inertia`] and [`pseudo_inertia`] (the physical-possibility
//!   rules), [`sample_limits`] (what a sample of a robot's state and wrench may hold).
//! - What generated code runs on: [`Real`] (f64, f32 and [`Lanes`], SIMD across states),
//!   [`trig`] (the branch-free sine and cosine kernel), [`dispatch`] (a body's copies per
//!   instruction set, chosen once at run time), [`math`] (the float functions `core` lacks,
//!   std's or `libm`'s).
//!
//! `no_std` unless the `std` feature (default) is on.
//!
//! [defaults]: api::defaults

#![no_std]

#[cfg(feature = "std")]
extern crate std;

pub mod api;
mod capsule;
pub mod dispatch;
mod display;
mod dynamics;
pub mod inertia;
mod joint_axis;
mod lanes;
pub mod ldl;
pub mod math;
mod momentum;
mod payload;
mod pose;
pub mod pseudo_inertia;
mod real;
pub mod sample_limits;
pub mod trig;
mod wrench;

pub use nalgebra;

pub use capsule::{nearest_on_segment, point_segment_distance, segment_distance, Capsule};
pub use dynamics::{PayloadRegressor, RobotDynamics};
pub use inertia::{check_inertia, InertiaProblem};
pub use joint_axis::JointAxis;
pub use lanes::Lanes;
pub use momentum::Momentum;
pub use payload::{Payload, PayloadError, PayloadLimits, PAYLOAD_LIMITS};
pub use pose::Pose;
pub use real::Real;
pub use sample_limits::{Implausible, SampleLimits, SAMPLE_LIMITS};
pub use wrench::{Axis, Wrench};
