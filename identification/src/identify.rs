//! Inertial parameters identified from contact-free logs: from the base sensor's readings
//! (`sensor.rs`), from the joint (drive) torques with each joint's drive (`torques.rs`), or
//! from both at once, one parameter vector explaining both (`combined.rs`); and a payload from
//! the joint torques (`payload.rs`). Every fit runs in the same four steps over its channels
//! (sensor axes, joints):
//!
//! 1. The data, streamed into each channel's square-root information (`square_root.rs`), what
//!    the file's model leaves of the readings as the target: bounded memory, orthogonal
//!    rounding.
//! 2. What can be known (`identifiability.rs`): parameters a sensor offset hides at every
//!    state (the total weight as an Fz offset), held at the file's values (or a declared total
//!    mass); and those this log does not excite apart, which the least-squares fit holds at
//!    the file's values and the robot file leaves to the prior. The rest is identified.
//! 3. Each channel weighed by its noise, estimated from what the fit leaves and iterated: plain
//!    least squares of the identifiable subset (`least_squares.rs`), with each parameter's
//!    standard deviation.
//! 4. The robot file (`physical.rs`): every body's ten parameters (`bodies.rs`), the data and a
//!    prior towards the file (which decides only what the data leave open: how beta splits into
//!    the bodies, and weakly excited directions), each body physically possible
//!    (`constrained.rs`), drive terms non-negative.

mod bodies;
pub mod combined;
mod constrained;
mod identifiability;
mod least_squares;
pub mod payload;
mod physical;
mod sensor;
mod square_root;
pub mod torques;
pub mod workflow;

pub use combined::{
    identify_combined, identify_combined_log, CombinedFit, CombinedIdentified,
    CombinedLogIdentification, CombinedOptions, CombinedSample, SeenAlone,
};
pub use identifiability::AXES;
pub use payload::{
    identify_payload, identify_payload_log, PayloadChannel, PayloadIdentified, PayloadOptions,
    PayloadSample, PayloadSource, PAYLOAD_NAMES, PAYLOAD_UNITS,
};
pub use sensor::{identify, prediction_rms, BaseFit, Identified, IdentifyOptions, Sample};
pub use torques::{
    identify_torque_log, identify_torques, torque_prediction_rms, TorqueFit, TorqueIdentified,
    TorqueLogIdentification, TorqueOptions, TorqueSample, SMOOTHING_GRID,
};
pub use workflow::{
    identify_log, residual_rms, residuals, LogIdentification, LogIdentificationConfig,
};

use dh_core::inertia::PARAMETERS;

/// Parameters per link: m, MSx, MSy, MSz, Jxx, Jxy, Jxz, Jyy, Jyz, Jzz.
const PER_LINK: usize = PARAMETERS;

/// Rounds of noise estimation at most (they converge in three or four).
const NOISE_ROUNDS: usize = 8;

/// How far the parameters may plausibly be from the file's (one standard deviation each): what
/// decides the directions the data leave open.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Prior {
    /// Of each link's mass.
    pub mass_fraction: f64,
    /// Of each centre of mass, m.
    pub com_offset: f64,
    /// Of each link's inertia tensor, relative to its largest principal moment.
    pub inertia_fraction: f64,
}

impl Prior {
    /// Every setting finite and positive, or which one is not.
    pub fn validate(&self) -> Result<(), String> {
        for (name, value) in [
            ("mass_fraction", self.mass_fraction),
            ("com_offset", self.com_offset),
            ("inertia_fraction", self.inertia_fraction),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(format!(
                    "prior setting `{name}` must be finite and > 0, found {value}"
                ));
            }
        }
        Ok(())
    }
}

impl Default for Prior {
    fn default() -> Self {
        Prior {
            mass_fraction: 0.05,
            com_offset: 0.02,
            inertia_fraction: 0.1,
        }
    }
}

/// What the data say of a base parameter.
#[derive(Clone, Debug, PartialEq)]
pub enum Seen {
    /// Identified, with one standard deviation from the data alone (the prior left out).
    Identified { standard_deviation: f64 },
    /// The sensor offset along these axes reads the same at every state: only their sum is
    /// seen, in any log. Kept at the file's value (or the declared total mass).
    Confounded { offsets: Vec<usize> },
    /// This log does not excite it apart from the others: the least-squares fit keeps the
    /// file's value, the robot file the prior's (near the file's, where the constraint
    /// allows). Another log, moving more joints, could fix it.
    NotExcited,
}

/// A base parameter as identified: what it combines, its value in the file, in the identified
/// robot and in the plain least-squares fit, and what the data say of it.
#[derive(Clone, Debug, PartialEq)]
pub struct IdentifiedBase {
    pub formula: String,
    pub file: f64,
    pub identified: f64,
    pub least_squares: f64,
    pub seen: Seen,
}

impl IdentifiedBase {
    /// One standard deviation from the data, or `None` where they do not fix it.
    pub fn standard_deviation(&self) -> Option<f64> {
        match self.seen {
            Seen::Identified { standard_deviation } => Some(standard_deviation),
            _ => None,
        }
    }
}

/// Whether a base parameter's formula is the mass of every one of `bodies` and nothing else.
fn is_total_mass(formula: &str, bodies: usize) -> bool {
    let terms: Vec<&str> = formula.split(" + ").collect();
    terms.len() == bodies
        && terms.iter().all(|term| {
            term.strip_prefix('M')
                .is_some_and(|n| n.parse::<usize>().is_ok())
        })
}

fn describe(formula: &str, bodies: usize) -> String {
    if is_total_mass(formula, bodies) {
        format!("the total mass ({formula})")
    } else {
        format!("`{formula}`")
    }
}

/// The confounded parameters among `base` in plain words: "the total mass (M0 + ... + M6) and
/// the Fz offset: only their sum is seen; the file's (or the declared) total mass is kept".
fn confounded_in_words(base: &[IdentifiedBase], bodies: usize) -> Vec<String> {
    base.iter()
        .filter_map(|b| match &b.seen {
            Seen::Confounded { offsets } => Some(format!(
                "{} and {}: only their sum is seen; {} is kept",
                describe(&b.formula, bodies),
                identifiability::offsets_in_words(offsets),
                if is_total_mass(&b.formula, bodies) {
                    "the file's (or the declared) total mass"
                } else {
                    "the file's value"
                }
            )),
            _ => None,
        })
        .collect()
}

/// Identified parameters the data fix to worse than 10 % (one standard deviation): weakly
/// excited; the prior has a say in them.
fn weakly_identified(parameters: &[IdentifiedBase]) -> Vec<&IdentifiedBase> {
    parameters
        .iter()
        .filter(|b| {
            b.standard_deviation()
                .is_some_and(|sd| sd > 0.1 * b.identified.abs().max(b.file.abs()))
        })
        .collect()
}
