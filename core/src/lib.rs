//! The value types and the trait that generated robot types, runtime models, the collision
//! monitor and identification share: [`Wrench`], [`Axis`], [`Capsule`], [`Payload`],
//! [`JointFriction`],
//! [`RobotDynamics`], the physical-possibility rule for inertia, and
//! the few float functions that `no_std` code needs from `libm`.
//!
//! `no_std` unless the `std` feature (default) is on. Users reach all of it through the
//! `dh-dynamics` facade.

#![no_std]

#[cfg(feature = "std")]
extern crate std;

mod capsule;
pub mod dispatch;
mod dynamics;
mod friction;
pub mod inertia;
mod joint_axis;
mod lanes;
pub mod math;
mod payload;
mod payload_estimation;
pub mod pseudo_inertia;
mod real;
pub mod trig;
mod wrench;

pub use nalgebra;

pub use capsule::{nearest_on_segment, point_segment_distance, segment_distance, Capsule};
pub use dynamics::{PayloadRegressor, RobotDynamics};
pub use friction::{FrictionError, FrictionEstimator, JointFriction};
pub use inertia::{check_inertia, InertiaProblem};
pub use joint_axis::JointAxis;
pub use lanes::Lanes;
pub use payload::{Payload, PayloadError};
pub use payload_estimation::{EstimatorConfig, EstimatorError, PayloadEstimate, PayloadEstimator};
pub use real::Real;
pub use wrench::{Axis, Wrench};
