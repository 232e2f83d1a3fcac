//! Watching a robot while it works: the last stage of the pipeline (`docs/architecture.md`),
//! which runs in the controller's cycle beside the generated code. `no_std` and without
//! allocation: every monitor is a fixed-size value, bad data is an error value that changes
//! nothing. Users reach it through the `dh-dynamics` facade.
//!
//! - [`collision`]: the [`CollisionMonitor`] on the base force/torque sensor, with announced
//!   payload changes;
//! - [`base_momentum`]: the [`BaseMomentumMonitor`], a momentum observer on the base sensor
//!   and the encoders, which needs no accelerations;
//! - [`joint_monitor`]: the [`JointMonitor`], a momentum observer on the drives' torques, and
//!   [`identify_friction`];
//! - [`localisation`]: where on the robot's capsules a contact was, from the base wrench or
//!   impulse and the joints' ([`ImpulseHistory`] keeps the joints' running impulse);
//! - the estimators beside a controller: [`PayloadEstimator`] (what the robot carries, from
//!   contact-free samples) and [`FrictionEstimator`] with [`JointFriction`];
//! - what the monitors share: `error` (what a refused sample or setting reports), `detector`
//!   (debounce and hysteresis), `judgement` (a base wrench's six axes against their
//!   thresholds), `contact_run` (a base contact's impulse and pose), `input` (the checks every
//!   sample passes), `ring` (the last samples, without allocation), `surface` (capsule
//!   geometry).

#![no_std]

#[cfg(feature = "std")]
extern crate std;

pub mod base_momentum;
pub mod collision;
mod contact_run;
mod detector;
mod error;
mod friction;
mod impulse_history;
mod input;
pub mod joint_monitor;
mod judgement;
pub mod localisation;
mod payload_estimation;
mod ring;
mod surface;

// The value types the monitors work on, named at the root as the modules write them.
use dh_core::{Axis, Capsule, JointAxis, Payload, PayloadError, RobotDynamics, Wrench};

pub use base_momentum::{BaseMomentumConfig, BaseMomentumMonitor, MomentumStatus, SensorSampling};
pub use collision::{
    CollisionEvent, CollisionMonitor, ContactImpulse, Health, Limits, MonitorConfig, MonitorError,
    PayloadChangeConfig, PayloadPhase, Status,
};
pub use friction::{FrictionError, FrictionEstimator, JointFriction};
pub use impulse_history::ImpulseHistory;
pub use joint_monitor::{
    identify_friction, DriveSample, JointEvent, JointMonitor, JointMonitorConfig, JointStatus,
};
pub use localisation::{
    fit_contact, fit_contact_on, fit_contact_with_joints, locate_contact, ContactEstimate,
    ContactFit, JointImpulse, LineOfAction,
};
pub use payload_estimation::{
    EstimatorConfig, EstimatorError, PayloadEstimate, PayloadEstimator, MAX_REGRESSOR_ENTRY,
};
