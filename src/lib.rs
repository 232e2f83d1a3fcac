//! Straight-line Newton-Euler dynamics, generated at compile time from a Denavit-Hartenberg
//! robot file, for base force/torque sensor compensation.
//!
//! ```
//! use dh_dynamics::RobotDynamics;
//! dh_dynamics::dh_robot!("robots/kuka_kr1000.yaml");
//!
//! let (q, qd, qdd) = ([0.1; 6], [0.2; 6], [0.0; 6]);
//! let raw = dh_dynamics::Wrench::ZERO; // what the sensor reads
//! let compensated = raw - KukaKr1000Titan::base_wrench(&q, &qd, &qdd);
//! // At rest the robot weighs on the sensor with its whole mass.
//! let w = KukaKr1000Titan::gravity_wrench(&q);
//! assert!((w.force[2] + 9.80665 * KukaKr1000Titan::TOTAL_MASS).abs() < 1e-9);
//! // Generic code sees the same robot through the trait.
//! assert_eq!(KukaKr1000Titan.total_mass(), KukaKr1000Titan::TOTAL_MASS);
//! # let _ = compensated;
//! ```
//!
//! The robot-file format is described in `docs/robot-file.md` of the repository; the path is
//! relative to the calling crate's `Cargo.toml`. A `.urdf` path works too: the URDF's serial
//! chain is converted exactly to modified D-H (`docs/urdf.md`).
//!
//! This crate is the front door; the work is done behind it (`docs/architecture.md`):
//! `dh-macro` and `dh-codegen` turn the robot file into code at compile time, `dh-core` holds
//! the trait and value types that code uses, `dh-monitor` the monitors that watch a running
//! robot, and, with the `std` feature, `dh-model` the runtime model. Its modules:
//!
//! - [`generated`]: what `dh_robot!` generates, function by function;
//! - [`collision`], [`base_momentum`], [`joint_monitor`], [`localisation`]: the monitors on the
//!   base sensor (from accelerations, and from the robot's momentum without them) and the
//!   drives' torques, and where a contact was (re-exported from `dh-monitor`);
//! - [`dispatch`], [`trig`]: how generated code picks its copy for the CPU, and its
//!   trigonometry; [`nalgebra`]: the linear-algebra crate of the value types;
//! - [`model`] (with `std`): robot files at run time, the runtime model, the robot-file writer.
//!
//! With `default-features = false` the crate is `#![no_std]`: generated code, [`Wrench`],
//! [`RobotDynamics`], the [`CollisionMonitor`], the [`BaseMomentumMonitor`], the
//! [`JointMonitor`] on the drives' torques and localisation, with `libm` for trigonometry.
//! The `std` feature (default) adds the runtime model of `dh-model` ([`Robot`],
//! [`RuntimeRobot`], the robot-file writer); identification from logs is the
//! `dh-identification` crate.

#![no_std]

#[cfg(feature = "std")]
extern crate std;

/// How generated functions take their AVX2 copy (`docs/variants.md`).
pub use dh_core::dispatch;
/// The linear-algebra crate of the value types (`Vector3`, `SMatrix`), re-exported so that
/// users' code names the same versions.
pub use dh_core::nalgebra;
pub use dh_core::trig;
pub use dh_core::{
    Axis, Capsule, Implausible, JointAxis, Lanes, Momentum, Payload, PayloadError, PayloadLimits,
    PayloadRegressor, Pose, Real, RobotDynamics, SampleLimits, Wrench, PAYLOAD_LIMITS,
    SAMPLE_LIMITS,
};
pub use dh_monitor::{base_momentum, collision, joint_monitor, localisation};
pub use dh_monitor::{
    fit_contact, fit_contact_on, fit_contact_with_joints, identify_friction, locate_contact,
    BaseMomentumConfig, BaseMomentumMonitor, CollisionEvent, CollisionMonitor, ContactEstimate,
    ContactFit, ContactImpulse, DriveSample, EstimatorConfig, EstimatorError, FrictionError,
    FrictionEstimator, Health, ImpulseHistory, JointEvent, JointFriction, JointImpulse,
    JointMonitor, JointMonitorConfig, JointStatus, Limits, LineOfAction, MomentumStatus,
    MonitorConfig, MonitorError, PayloadChangeConfig, PayloadEstimate, PayloadEstimator,
    PayloadPhase, SensorSampling, Status, MAX_REGRESSOR_ENTRY,
};

/// The runtime model: robot files read at run time, the recursion and each generated
/// function's recording over f64, kinematics, base parameters and the robot-file writer.
#[cfg(feature = "std")]
pub use dh_model as model;
#[cfg(feature = "std")]
pub use dh_model::{FileError, Robot, RuntimeRobot};

/// Generates a unit struct named after the robot file's `name` (UpperCamelCase) with `DOF`,
/// `NAME`, `JOINT_NAMES`, `TOTAL_MASS` and the straight-line functions listed in [`generated`]
/// (with their operation counts in the type's documentation), and implements
/// [`RobotDynamics`] for it. After the path, the options `f32` and `batch` add single-precision
/// and batch variants of the Newton-Euler functions (`docs/variants.md`). The path may name a
/// robot file (`docs/robot-file.md`), a URDF or a robot file that refers to one
/// (`docs/urdf.md`). Any problem in the file is a compile error that names the file, the key or
/// element, and the line.
#[macro_export]
macro_rules! dh_robot {
    ($($input:tt)*) => {
        $crate::__private::dh_robot_impl! { [$crate] $($input)* }
    };
}

/// This page: every function of the API table, for the documentation.
macro_rules! document_generated_functions {
    ($({
        name: $name:ident,
        with_payload: [$($with_payload:ident)?],
        inputs: [$first:ident $(, $input:ident)*],
        output: $output:tt,
        kind: $kind:ident,
        variants: [$($variant:ident),*],
        default: $default:tt,
        doc: $doc:literal,
    })*) => {
        /// What [`dh_robot!`] generates for a robot of `N` joints: associated functions of the
        /// robot's type, each also a method of [`RobotDynamics`], every joint vector
        /// `&[f64; N]` in SI units and every wrench in {S}. A function marked "payload" has a
        /// variant of that name with `payload: &Payload` (fixed to the last link) as its last
        /// argument; one marked `` `f32`; `batch` `` has `_f32` and `_batch` variants when the
        /// macro is asked for them. The list is the API table of `dh_core::api`, from which the trait,
        /// the runtime model and the generator are made. Beside them, for robots the
        /// base-parameter analysis covers, the type has `base_wrench_regressor` with
        /// `BASE_PARAMETERS`, `BASE_PARAMETER_NAMES` and `base_parameters()`, for
        /// identification. Every type also has the trait's `jacobian_at(q, link, point)`: the
        /// Jacobian of a point fixed to a link, from `forward_kinematics` and `joint_axes`.
        ///
        $(
            #[doc = concat!(
                "- `", stringify!($name), "(", stringify!($first), $(", ", stringify!($input),)* ")`",
                $("; payload: `", stringify!($with_payload), "`",)?
                $("; `", stringify!($variant), "`",)*
                ": ", $doc, "."
            )]
        )*
        pub mod generated {}
    };
}

dh_core::robot_api!(document_generated_functions);

/// Paths that generated code uses, so that nothing in the caller's scope changes their
/// meaning. Not part of the public API.
#[doc(hidden)]
pub mod __private {
    pub use core::include_bytes;
    pub use core::option::Option::{self, None, Some};
    pub use core::primitive::{f32, f64, str, usize};
    pub use core::unreachable;
    pub use dh_core::dispatch::{fastest, fastest_lanes, unfused, Compiled, Fusion};
    pub use dh_core::math::{cos, sin, sin_cos};
    pub use dh_core::nalgebra::{ArrayStorage, SMatrix};
    pub use dh_core::{
        Capsule, JointAxis, Lanes, Momentum, Payload, PayloadRegressor, Pose, Real, RobotDynamics,
        Wrench,
    };
    pub use dh_macro::dh_robot_impl;
}

/// The Rust blocks of README.md and the docs' pages, compiled and run as documentation tests
/// (fragments are marked `rust,ignore`; `tests/docs_code.rs` parses those).
#[cfg(doctest)]
mod documentation {
    #[doc = include_str!("../README.md")]
    struct Readme;
    #[doc = include_str!("../docs/architecture.md")]
    struct Architecture;
    #[doc = include_str!("../docs/base-momentum-monitor.md")]
    struct BaseMomentumMonitor;
    #[doc = include_str!("../docs/case-study.md")]
    struct CaseStudy;
    #[doc = include_str!("../docs/cli.md")]
    struct Cli;
    #[doc = include_str!("../docs/identification.md")]
    struct Identification;
    #[doc = include_str!("../docs/joint-monitor.md")]
    struct JointMonitor;
    #[doc = include_str!("../docs/kinematics.md")]
    struct Kinematics;
    #[doc = include_str!("../docs/payload.md")]
    struct Payload;
    #[doc = include_str!("../docs/python.md")]
    struct Python;
    #[doc = include_str!("../docs/robot-file.md")]
    struct RobotFile;
    #[doc = include_str!("../docs/urdf.md")]
    struct Urdf;
    #[doc = include_str!("../docs/validation.md")]
    struct Validation;
    #[doc = include_str!("../docs/variants.md")]
    struct Variants;
}
