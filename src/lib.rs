//! Straight-line Newton-Euler dynamics, generated at compile time from a Denavit-Hartenberg
//! robot file, for base force/torque sensor compensation.
//!
//! ```
//! dh_dynamics::dh_robot!("robots/kuka_kr1000.yaml");
//!
//! let (q, qd, qdd) = ([0.1; 6], [0.2; 6], [0.0; 6]);
//! let raw = dh_dynamics::Wrench::ZERO; // what the sensor reads
//! let compensated = raw - KukaKr1000Titan::base_wrench(&q, &qd, &qdd);
//! // At rest the robot weighs on the sensor with its whole mass.
//! let w = KukaKr1000Titan::gravity_wrench(&q);
//! assert!((w.force[2] + 9.80665 * KukaKr1000Titan::TOTAL_MASS).abs() < 1e-9);
//! # let _ = compensated;
//! ```
//!
//! The file format is described in `shared/spec/robot-description.md` (robot description
//! format, version 1); the path is relative to the calling crate's `Cargo.toml`.

pub mod collision;
pub mod localisation;
mod wrench;

pub use collision::{
    Axis, CollisionEvent, CollisionMonitor, ContactImpulse, MonitorConfig, MonitorError, Status,
};
pub use localisation::{
    fit_contact, locate_contact, Capsule, ContactEstimate, ContactFit, LineOfAction,
};
pub use wrench::Wrench;

/// Generates a unit struct named after the robot file's `name` (UpperCamelCase) with `DOF`,
/// `base_wrench`, `gravity_wrench`, `joint_torques`, `base_wrench_and_joint_torques` and
/// `capsules`.
/// Any problem in the file is a compile error that names the file, the key and the line.
#[macro_export]
macro_rules! dh_robot {
    ($($input:tt)*) => {
        $crate::__private::dh_robot_impl! { [$crate] $($input)* }
    };
}

/// What every generated robot type implements, so code can be generic over robots.
pub trait RobotDynamics<const N: usize> {
    /// `name` in the robot file.
    const NAME: &'static str;
    /// Joint names from the base to the flange.
    const JOINT_NAMES: [&'static str; N];
    /// Mass of all links, the base link included, kg.
    const TOTAL_MASS: f64;
    /// Wrench that the robot exerts on the sensor, in {S}, moment about the origin of {S}.
    fn base_wrench(q: &[f64; N], qd: &[f64; N], qdd: &[f64; N]) -> Wrench;
    /// The base wrench with `qd = qdd = 0`.
    fn gravity_wrench(q: &[f64; N]) -> Wrench;
    /// Joint torques (forces for prismatic joints) that produce this motion.
    fn joint_torques(q: &[f64; N], qd: &[f64; N], qdd: &[f64; N]) -> [f64; N];
    /// Both from one pass of the recursion.
    fn base_wrench_and_joint_torques(
        q: &[f64; N],
        qd: &[f64; N],
        qdd: &[f64; N],
    ) -> (Wrench, [f64; N]);
    /// Each link's capsule in {S} at `q` (`None` where the file gives none).
    fn capsules(q: &[f64; N]) -> [Option<Capsule>; N];
}

/// Paths that generated code uses. Not part of the public API.
#[doc(hidden)]
pub mod __private {
    pub use crate::Wrench;
    pub use dh_macro::dh_robot_impl;
}
