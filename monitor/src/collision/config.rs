//! The monitor's settings and plausibility limits.

use super::{MonitorError, PayloadChangeConfig};
use crate::detector::validate_debounce;

/// Settings of a [`CollisionMonitor`](super::CollisionMonitor). [`MonitorConfig::default`] suits a 1 kHz loop and a
/// sensor with a few newtons of noise.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MonitorConfig {
    /// Threshold on each force axis, N.
    pub force_threshold: f64,
    /// Threshold on each moment axis, N*m.
    pub moment_threshold: f64,
    /// Each axis's threshold grows by this fraction of the magnitude of the predicted dynamic
    /// wrench on that axis (`base_wrench - gravity_wrench`).
    pub dynamic_fraction: f64,
    /// Time constant of the first-order low-pass filter on the compensated wrench, s
    /// (y += dt / (tau + dt) * (x - y)); 0 disables it.
    pub filter_time_constant: f64,
    /// Samples in a row above threshold before a contact is raised. A sample counts when the
    /// filtered wrench is above its threshold and the sample's own compensated wrench is at
    /// least at the release level (`release_ratio` times the threshold) on some axis: the
    /// filter alone would carry one outlier over several samples.
    pub debounce_samples: u32,
    /// A contact clears after this many samples in a row with every axis below
    /// `release_ratio` times its threshold.
    pub release_samples: u32,
    pub release_ratio: f64,
    /// Largest accepted time step between samples, s; a larger one is a stale sample.
    pub max_sample_gap: f64,
    /// Time constant, s, with which the bias follows the compensated wrench while nothing
    /// is touching the robot (no contact and no run above threshold), so that the sensor's
    /// slow drift does not add up after the tare; 0 keeps the tare's bias. A push that
    /// builds up over many time constants is taken for drift.
    pub bias_time_constant: f64,
    /// How long after its first sample a contact's impulse is integrated at most, s (see
    /// [`ContactImpulse`](super::ContactImpulse)): long enough for the position loops to bring the robot back to
    /// its commanded motion after an impact, about six of their time constants; longer adds
    /// only sensor noise.
    pub impulse_window: f64,
    /// Also raise a contact when the six axes together are above threshold: when
    /// sqrt(sum over the axes of (value / threshold)^2) exceeds this, although no axis alone
    /// does. A contact shows on several axes at once and noise rarely does, so this catches
    /// contacts earlier at the same false-alarm rate; 0 turns it off. With independent noise of
    /// the same size on every axis, 1.2 to 1.3 times the per-axis ratio keeps the false alarms
    /// of the two tests alike.
    pub combined_threshold: f64,
    /// What a sample may hold at most (larger values are refused as implausible, so that one
    /// absurd sample cannot blind the monitor).
    pub limits: Limits,
    /// How an announced grasp or release is handled.
    pub payload_change: PayloadChangeConfig,
}

/// Plausibility limits on a sample: each value beyond its limit (in magnitude) is refused with
/// [`MonitorError::Implausible`]. The defaults are far beyond any industrial robot and sensor
/// and only keep numbers out that would overflow the compensation; set them to the robot's
/// joint limits and the sensor's range to refuse absurd samples early.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// |t|, s: time since epoch fits (1.7e9 s); beyond 1e12 s steps of a millisecond are no
    /// longer representable.
    pub time: f64,
    /// |q|, rad (m for prismatic joints).
    pub position: f64,
    /// |qd|, rad/s (m/s).
    pub velocity: f64,
    /// |qdd|, rad/s^2 (m/s^2).
    pub acceleration: f64,
    /// Each force component of the raw reading, N: the sensor's range.
    pub force: f64,
    /// Each moment component of the raw reading, N*m.
    pub moment: f64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            time: 1e12,
            position: 1e3,
            velocity: 1e2,
            acceleration: 1e4,
            force: 1e7,
            moment: 1e7,
        }
    }
}

impl Default for MonitorConfig {
    fn default() -> Self {
        MonitorConfig {
            force_threshold: 20.0,
            moment_threshold: 25.0,
            dynamic_fraction: 0.005,
            filter_time_constant: 0.002,
            debounce_samples: 3,
            release_samples: 50,
            release_ratio: 0.5,
            max_sample_gap: 0.01,
            bias_time_constant: 60.0,
            impulse_window: 0.2,
            combined_threshold: 0.0,
            limits: Limits::default(),
            payload_change: PayloadChangeConfig::default(),
        }
    }
}

impl MonitorConfig {
    /// Every setting in range, or the first that is not.
    pub fn validate(&self) -> Result<(), MonitorError> {
        let config = self;
        let positive = |v: f64| v.is_finite() && v > 0.0;
        let non_negative = |v: f64| v.is_finite() && v >= 0.0;
        if !positive(config.force_threshold) {
            return Err(MonitorError::InvalidConfig("force_threshold must be > 0"));
        }
        if !positive(config.moment_threshold) {
            return Err(MonitorError::InvalidConfig("moment_threshold must be > 0"));
        }
        if !non_negative(config.dynamic_fraction) {
            return Err(MonitorError::InvalidConfig("dynamic_fraction must be >= 0"));
        }
        if !non_negative(config.filter_time_constant) {
            return Err(MonitorError::InvalidConfig(
                "filter_time_constant must be >= 0",
            ));
        }
        validate_debounce(
            config.debounce_samples,
            config.release_samples,
            config.release_ratio,
        )?;
        if !positive(config.max_sample_gap) {
            return Err(MonitorError::InvalidConfig("max_sample_gap must be > 0"));
        }
        if !non_negative(config.combined_threshold) {
            return Err(MonitorError::InvalidConfig(
                "combined_threshold must be >= 0",
            ));
        }
        if !positive(config.impulse_window) {
            return Err(MonitorError::InvalidConfig("impulse_window must be > 0"));
        }
        if !non_negative(config.bias_time_constant) {
            return Err(MonitorError::InvalidConfig(
                "bias_time_constant must be >= 0",
            ));
        }
        let p = &config.payload_change;
        if !non_negative(p.settle_time) || !positive(p.estimation_time) {
            return Err(MonitorError::InvalidConfig(
                "payload_change: settle_time must be >= 0 and estimation_time > 0",
            ));
        }
        if !(p.threshold_factor.is_finite() && p.threshold_factor >= 1.0) {
            return Err(MonitorError::InvalidConfig(
                "payload_change.threshold_factor must be >= 1",
            ));
        }
        if !non_negative(p.uncertainty_gate) {
            return Err(MonitorError::InvalidConfig(
                "payload_change.uncertainty_gate must be >= 0",
            ));
        }
        if p.reestimate_samples == 0 {
            return Err(MonitorError::InvalidConfig(
                "payload_change.reestimate_samples must be >= 1",
            ));
        }
        let e = &p.estimator;
        if ![e.force_noise, e.moment_noise, e.max_mass, e.max_offset]
            .iter()
            .all(|&v| positive(v))
        {
            return Err(MonitorError::InvalidConfig(
                "payload_change.estimator: every value must be finite and > 0",
            ));
        }
        let l = &config.limits;
        if ![
            l.time,
            l.position,
            l.velocity,
            l.acceleration,
            l.force,
            l.moment,
        ]
        .iter()
        .all(|&v| positive(v))
        {
            return Err(MonitorError::InvalidConfig(
                "every limit must be finite and > 0",
            ));
        }
        Ok(())
    }
}
