//! The source article's case study on the KUKA KR 1000 titan: the generated base-wrench
//! compensation against a MuJoCo simulation in the role of ADAMS (the article's Table 2;
//! `validation/case_study.py` made the data, see its header for the trajectory, controller and
//! integrator), and the base force/torque sensor's collision monitor on simulated contacts.
//! The binary (`src/main.rs`) runs every study, writes each one's full tables to `report.txt`,
//! `summary.json`, the identified robot file and the plots, and prints a screen of headlines
//! ([`headlines`]); this library holds the parts, so that the tests in `tests/` and the
//! examples in `examples/` can reach them.
//!
//! The studies ([`studies`], each with `run`, `report` and `summary`):
//! [`studies::compensation`], [`studies::collision`], [`studies::mismatch`],
//! [`studies::identification`], [`studies::clean_logs`], [`studies::drive_identification`],
//! [`studies::carrying`], [`studies::fused`].
//!
//! What they share:
//!
//! - [`data`]: the committed recordings under `validation/` and the robot file
//!   ([`data::carrying`]: the carrying dataset);
//! - [`f32z`]: the collision datasets' compressed table format;
//! - [`batch`]: base wrenches of whole logs, eight states per call of the batch function;
//! - [`measurement`]: the seeded sensor, encoder and drive models, and the state estimated
//!   from encoder positions;
//! - [`settings`]: the base monitor's settings the studies share, and how long they replay;
//! - [`replay`]: the tare, one sample measured and fed to the monitor, the contact-free cycles
//!   back to back;
//! - [`contact`]: where a simulated contact really was, and whether a pusher could reach it;
//! - [`detection`]: detection by the base sensor evaluated on a collision dataset, its figures
//!   printed and summarised;
//! - [`drives`]: the drives' side of fused detection;
//! - [`stats`]: percentiles, fractions, maxima, root mean squares;
//! - [`report`]: the files written and `summary.json` put together; [`headlines`]: the
//!   closing screen, each study's figure against its goal, read from `summary.json`;
//! - [`plots`]: the figures, as SVG and PNG.

/// `writeln!` into a study's report text (writing to a `String` cannot fail).
macro_rules! outln {
    ($out:expr) => {
        $out.push('\n')
    };
    ($out:expr, $($arg:tt)*) => {{
        use std::fmt::Write as _;
        let _ = writeln!($out, $($arg)*);
    }};
}

pub mod batch;
pub mod contact;
pub mod data;
pub mod detection;
pub mod drives;
pub mod f32z;
pub mod headlines;
pub mod measurement;
pub mod plots;
pub mod replay;
pub mod report;
pub mod settings;
pub mod stats;
pub mod studies;

dh_dynamics::dh_robot!("../robots/kuka_kr1000.yaml", batch);

/// The robot of the case study, compiled from `robots/kuka_kr1000.yaml`.
pub use KukaKr1000Titan as Robot;
/// Its number of joints.
pub const N: usize = Robot::DOF;
/// The names of the six wrench axes, in `Wrench::to_array` order.
pub const AXES: [&str; 6] = ["Fx", "Fy", "Fz", "Mx", "My", "Mz"];
