//! The base momentum monitor's settings.

use crate::collision::Limits;
use crate::detector::validate_debounce;
use crate::MonitorError;

/// What each sensor reading handed to [`BaseMomentumMonitor::update`](super::BaseMomentumMonitor::update)
/// stands for, and so how the sensor's integral over a step is taken.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SensorSampling {
    /// The sensor's mean over the step since the previous sample (a sensor that averages over
    /// its sample period): the integral is the reading times the step, exactly.
    #[default]
    PeriodMean,
    /// The wrench at the sample's instant: the integral by the trapezoidal rule over this
    /// reading and the previous one, which is off where the wrench jumps within the step (a
    /// drive torque switched at the sample).
    Instant,
}

/// Settings of a [`BaseMomentumMonitor`](super::BaseMomentumMonitor). The defaults suit a
/// 1 kHz loop and a sensor with a few newtons of noise, as the
/// [`CollisionMonitor`](crate::CollisionMonitor)'s do.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BaseMomentumConfig {
    /// The observer's gain K, 1/s: the residual follows the external wrench with the time
    /// constant 1/K, and carries K times the momentum's error (the velocity estimate's
    /// noise times the inertia; module docs).
    pub gain: f64,
    pub sampling: SensorSampling,
    /// Threshold on each force axis of the residual, N.
    pub force_threshold: f64,
    /// Threshold on each moment axis, N*m.
    pub moment_threshold: f64,
    /// Each axis's threshold grows by this fraction of the magnitude of the momentum's mean
    /// rate of change over the step on that axis (what the motion costs the base: the
    /// accelerations' part of `base_wrench - gravity_wrench`, without accelerations).
    pub dynamic_fraction: f64,
    /// Also raise a contact when the six axes together are above threshold:
    /// sqrt(sum over the axes of (residual / threshold)^2) above this; 0 turns it off (as
    /// [`MonitorConfig::combined_threshold`](crate::MonitorConfig::combined_threshold)).
    pub combined_threshold: f64,
    /// Samples in a row above threshold before a contact is raised. A sample counts when the
    /// residual is above its threshold and the step's own estimate is at least at the release
    /// level on some axis (so that the filter cannot stretch one outlier over the debounce).
    pub debounce_samples: u32,
    /// A contact clears after this many samples in a row with every axis below
    /// `release_ratio` times its threshold.
    pub release_samples: u32,
    pub release_ratio: f64,
    /// How long after its onset a contact's impulse is integrated at most, s
    /// ([`ContactImpulse`](crate::ContactImpulse)). The step estimates are the external
    /// wrench itself, whatever the servo does, so the window needs only to cover the contact.
    pub impulse_window: f64,
    /// Time constant, s, with which the bias follows the step estimates while nothing is
    /// touching the robot (the sensor's slow drift after the tare); 0 keeps the tare's bias.
    pub bias_time_constant: f64,
    /// Largest accepted time step between samples, s; a larger one is a gap.
    pub max_sample_gap: f64,
    /// What a sample may hold at most: time, positions, velocities, the sensor's range (the
    /// acceleration's limit is not read: the monitor takes none).
    pub limits: Limits,
}

impl Default for BaseMomentumConfig {
    fn default() -> Self {
        BaseMomentumConfig {
            gain: 50.0,
            sampling: SensorSampling::PeriodMean,
            force_threshold: 20.0,
            moment_threshold: 25.0,
            dynamic_fraction: 0.005,
            combined_threshold: 0.0,
            debounce_samples: 3,
            release_samples: 50,
            release_ratio: 0.5,
            impulse_window: 0.2,
            bias_time_constant: 60.0,
            max_sample_gap: 0.01,
            limits: Limits::default(),
        }
    }
}

impl BaseMomentumConfig {
    /// Every setting in range, or the first that is not.
    pub fn validate(&self) -> Result<(), MonitorError> {
        let positive = |v: f64| v.is_finite() && v > 0.0;
        let non_negative = |v: f64| v.is_finite() && v >= 0.0;
        if !positive(self.gain) {
            return Err(MonitorError::InvalidConfig("gain must be > 0"));
        }
        if !positive(self.force_threshold) || !positive(self.moment_threshold) {
            return Err(MonitorError::InvalidConfig(
                "force_threshold and moment_threshold must be > 0",
            ));
        }
        if !non_negative(self.dynamic_fraction) {
            return Err(MonitorError::InvalidConfig("dynamic_fraction must be >= 0"));
        }
        if !non_negative(self.combined_threshold) {
            return Err(MonitorError::InvalidConfig(
                "combined_threshold must be >= 0",
            ));
        }
        validate_debounce(
            self.debounce_samples,
            self.release_samples,
            self.release_ratio,
        )?;
        if !positive(self.impulse_window) {
            return Err(MonitorError::InvalidConfig("impulse_window must be > 0"));
        }
        if !non_negative(self.bias_time_constant) {
            return Err(MonitorError::InvalidConfig(
                "bias_time_constant must be >= 0",
            ));
        }
        if !positive(self.max_sample_gap) {
            return Err(MonitorError::InvalidConfig("max_sample_gap must be > 0"));
        }
        let l = &self.limits;
        if ![l.time, l.position, l.velocity, l.force, l.moment]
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
