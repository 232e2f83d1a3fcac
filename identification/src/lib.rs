//! Learning a robot from its logs: the third stage of the pipeline (`docs/architecture.md`),
//! beside the generated code and the monitors and reached by neither. It reads logs, designs
//! excitation trajectories and identifies the inertial parameters that the base sensor sees
//! (or, from the joint torques, the links and each joint's drive; or both at once), and writes
//! them back as a robot file (through `dh-model`). Its users are the `dh` command and the case
//! study; the proc macro never depends on it, so `csv` stays out of its tree.
//!
//! - [`excitation`]: periodic joint trajectories whose regressor is well conditioned;
//! - [`log`]: a CSV log of joint states and sensor readings, read with located errors and
//!   differentiated by a zero-phase filter;
//! - the fit ([`identify`], [`identify_log`]): least squares with a prior towards the file and
//!   physically possible bodies by construction, and its report; from joint torques
//!   ([`identify_torques`], [`identify_torque_log`]) with the drives' armature and friction;
//!   from both at once, one parameter vector explaining both ([`identify_combined`],
//!   [`identify_combined_log`]); and a payload from the torques, the sensor or both
//!   ([`identify_payload`], [`identify_payload_log`]).

pub mod excitation;
mod identify;
pub mod log;

pub use identify::*;
