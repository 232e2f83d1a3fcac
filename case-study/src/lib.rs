//! The source article's case study on the KUKA KR 1000 titan, against a MuJoCo simulation in
//! the role of ADAMS (`validation/case_study.py` made the data; see its header for the
//! trajectory, controller and integrator). The binary (`src/main.rs`) runs it; this library
//! holds its parts, so that the tests in `tests/` can reach them:
//!
//! - [`data`]: the committed recordings under `validation/` and the robot file;
//! - [`measurement`]: the seeded sensor and encoder model, and the state estimated from
//!   encoder positions;
//! - [`evaluation`]: the compensation's errors (the article's Table 2), collision trials,
//!   false positives, identification;
//! - [`report`]: the printed tables and `summary.json`;
//! - [`plots`]: the figures, as SVG and PNG.

pub mod batch;
pub mod carrying;
pub mod data;
pub mod evaluation;
pub mod f32z;
pub mod fused;
pub mod identification;
pub mod measurement;
pub mod plots;
pub mod report;

dh_dynamics::dh_robot!("../robots/kuka_kr1000.yaml", batch);

/// The robot of the case study, compiled from `robots/kuka_kr1000.yaml`.
pub use KukaKr1000Titan as Robot;
/// Its number of joints.
pub const N: usize = Robot::DOF;
/// The names of the six wrench axes, in `Wrench::to_array` order.
pub const AXES: [&str; 6] = ["Fx", "Fy", "Fz", "Mx", "My", "Mz"];
