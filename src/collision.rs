//! Collision detection from a base force/torque sensor: the compensated reading
//! `raw - bias - base_wrench(q, qd, qdd)` stays near zero unless something touches the robot.
//!
//! Per control cycle the monitor takes the raw wrench and the joint state, computes the
//! compensation itself (any generated robot type, through [`RobotDynamics`]), low-pass filters
//! the compensated wrench, and compares each axis with a threshold that grows with the
//! predicted dynamic wrench (inertial terms are the least certain part of a model). Debounce
//! and hysteresis keep single noisy samples from raising or clearing a contact. No allocation,
//! no panics: bad data is an error value and changes nothing.

use crate::{RobotDynamics, Wrench};
use core::marker::PhantomData;

/// An axis of the wrench in {S}.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Axis {
    Fx,
    Fy,
    Fz,
    Mx,
    My,
    Mz,
}

impl Axis {
    pub const ALL: [Axis; 6] = [Axis::Fx, Axis::Fy, Axis::Fz, Axis::Mx, Axis::My, Axis::Mz];
}

/// Settings of a [`CollisionMonitor`]. [`MonitorConfig::default`] suits a 1 kHz loop and a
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
    /// Samples in a row above threshold before a contact is raised.
    pub debounce_samples: u32,
    /// A contact clears after this many samples in a row with every axis below
    /// `release_ratio` times its threshold.
    pub release_samples: u32,
    pub release_ratio: f64,
    /// Largest accepted time step between samples, s; a larger one is a stale sample.
    pub max_sample_gap: f64,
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
        }
    }
}

/// Which input was not a finite number.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Input {
    Time,
    Wrench,
    Position,
    Velocity,
    Acceleration,
}

/// Why a sample or a setting was refused. A refused sample changes no state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MonitorError {
    /// An input held NaN or an infinity.
    NonFinite(Input),
    /// The sample is not newer than the last one accepted (stale or repeated).
    NotNewer { last: f64, now: f64 },
    /// Too long since the last sample: the filter and the debounce state were reset, and
    /// this sample starts a new run.
    Gap { seconds: f64, max: f64 },
    /// A setting is out of range: which one.
    InvalidConfig(&'static str),
    /// `tare` was given no samples.
    NoTareSamples,
}

impl core::fmt::Display for MonitorError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            MonitorError::NonFinite(input) => write!(f, "{input:?} is not finite"),
            MonitorError::NotNewer { last, now } => {
                write!(f, "sample at {now} s is not newer than {last} s")
            }
            MonitorError::Gap { seconds, max } => {
                write!(f, "{seconds} s since the last sample (at most {max} s)")
            }
            MonitorError::InvalidConfig(what) => write!(f, "invalid setting: {what}"),
            MonitorError::NoTareSamples => f.write_str("tare needs at least one sample"),
        }
    }
}

impl std::error::Error for MonitorError {}

/// A contact was raised.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CollisionEvent {
    /// When the debounce completed, s.
    pub time: f64,
    /// The first sample of the run above threshold, s.
    pub onset: f64,
    /// The filtered compensated wrench at `time`, in {S}.
    pub wrench: Wrench,
    /// The axis furthest above its threshold.
    pub axis: Axis,
    /// |value| / threshold on that axis.
    pub ratio: f64,
}

/// What one sample gave.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Status {
    /// Filtered `raw - bias - base_wrench`, in {S}.
    pub compensated: Wrench,
    /// The thresholds in force for this sample, per axis.
    pub threshold: Wrench,
    /// Whether a contact is active (raised and not yet cleared).
    pub in_contact: bool,
    /// Set on the sample that raises a contact.
    pub event: Option<CollisionEvent>,
}

/// Collision monitor for a generated robot type `R` with `N` joints.
#[derive(Clone, Debug)]
pub struct CollisionMonitor<R, const N: usize> {
    config: MonitorConfig,
    bias: Wrench,
    filtered: Wrench,
    last_time: Option<f64>,
    above: u32,
    below: u32,
    onset: f64,
    in_contact: bool,
    robot: PhantomData<R>,
}

fn all_finite(values: &[f64]) -> bool {
    values.iter().all(|v| v.is_finite())
}

impl<R: RobotDynamics<N>, const N: usize> CollisionMonitor<R, N> {
    pub fn new(config: MonitorConfig) -> Result<Self, MonitorError> {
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
        if config.debounce_samples == 0 || config.release_samples == 0 {
            return Err(MonitorError::InvalidConfig(
                "debounce_samples and release_samples must be >= 1",
            ));
        }
        if !(config.release_ratio > 0.0 && config.release_ratio <= 1.0) {
            return Err(MonitorError::InvalidConfig(
                "release_ratio must be in (0, 1]",
            ));
        }
        if !positive(config.max_sample_gap) {
            return Err(MonitorError::InvalidConfig("max_sample_gap must be > 0"));
        }
        Ok(CollisionMonitor {
            config,
            bias: Wrench::ZERO,
            filtered: Wrench::ZERO,
            last_time: None,
            above: 0,
            below: 0,
            onset: 0.0,
            in_contact: false,
            robot: PhantomData,
        })
    }

    pub fn config(&self) -> &MonitorConfig {
        &self.config
    }

    /// The sensor bias taken by the last `tare`.
    pub fn bias(&self) -> Wrench {
        self.bias
    }

    pub fn in_contact(&self) -> bool {
        self.in_contact
    }

    /// Takes the sensor's bias with the robot at rest and untouched: the mean of
    /// `raw - gravity_wrench(q)` over the samples. Resets the filter and any contact.
    pub fn tare<'a>(
        &mut self,
        samples: impl IntoIterator<Item = (&'a Wrench, &'a [f64; N])>,
    ) -> Result<(), MonitorError> {
        let mut sum = [0.0; 6];
        let mut count = 0usize;
        for (raw, q) in samples {
            if !raw.is_finite() {
                return Err(MonitorError::NonFinite(Input::Wrench));
            }
            if !all_finite(q) {
                return Err(MonitorError::NonFinite(Input::Position));
            }
            let offset = (*raw - R::gravity_wrench(q)).to_array();
            for (s, o) in sum.iter_mut().zip(offset) {
                *s += o;
            }
            count += 1;
        }
        if count == 0 {
            return Err(MonitorError::NoTareSamples);
        }
        self.bias = Wrench::from_array(sum.map(|s| s / count as f64));
        self.reset();
        Ok(())
    }

    /// Forgets the filter state, the debounce counters and any active contact.
    pub fn reset(&mut self) {
        self.filtered = Wrench::ZERO;
        self.last_time = None;
        self.above = 0;
        self.below = 0;
        self.in_contact = false;
    }

    /// One control cycle: time `t` (s), the raw sensor wrench in {S}, and the joint state.
    pub fn update(
        &mut self,
        t: f64,
        raw: &Wrench,
        q: &[f64; N],
        qd: &[f64; N],
        qdd: &[f64; N],
    ) -> Result<Status, MonitorError> {
        let checks = [
            (t.is_finite(), Input::Time),
            (raw.is_finite(), Input::Wrench),
            (all_finite(q), Input::Position),
            (all_finite(qd), Input::Velocity),
            (all_finite(qdd), Input::Acceleration),
        ];
        if let Some((_, input)) = checks.iter().find(|(ok, _)| !ok) {
            return Err(MonitorError::NonFinite(*input));
        }
        let dt = match self.last_time {
            Some(last) if t <= last => return Err(MonitorError::NotNewer { last, now: t }),
            Some(last) if t - last > self.config.max_sample_gap => {
                let seconds = t - last;
                self.reset();
                self.last_time = Some(t);
                return Err(MonitorError::Gap {
                    seconds,
                    max: self.config.max_sample_gap,
                });
            }
            Some(last) => t - last,
            None => 0.0,
        };
        let predicted = R::base_wrench(q, qd, qdd);
        let dynamic = (predicted - R::gravity_wrench(q)).to_array();
        let compensated = (*raw - self.bias - predicted).to_array();
        let tau = self.config.filter_time_constant;
        let gain = if self.last_time.is_none() || tau == 0.0 {
            1.0
        } else {
            dt / (tau + dt)
        };
        let mut filtered = self.filtered.to_array();
        for (y, x) in filtered.iter_mut().zip(compensated) {
            *y += gain * (x - *y);
        }
        self.filtered = Wrench::from_array(filtered);
        self.last_time = Some(t);

        let threshold: [f64; 6] = core::array::from_fn(|k| {
            let base = if k < 3 {
                self.config.force_threshold
            } else {
                self.config.moment_threshold
            };
            base + self.config.dynamic_fraction * dynamic[k].abs()
        });
        let (axis, ratio) = (0..6)
            .map(|k| (k, filtered[k].abs() / threshold[k]))
            .fold((0, 0.0), |best, x| if x.1 > best.1 { x } else { best });
        let mut event = None;
        if self.in_contact {
            let quiet =
                (0..6).all(|k| filtered[k].abs() < self.config.release_ratio * threshold[k]);
            self.below = if quiet { self.below + 1 } else { 0 };
            if self.below >= self.config.release_samples {
                self.in_contact = false;
                self.below = 0;
                self.above = 0;
            }
        } else if ratio > 1.0 {
            if self.above == 0 {
                self.onset = t;
            }
            self.above += 1;
            if self.above >= self.config.debounce_samples {
                self.in_contact = true;
                self.below = 0;
                event = Some(CollisionEvent {
                    time: t,
                    onset: self.onset,
                    wrench: self.filtered,
                    axis: Axis::ALL[axis],
                    ratio,
                });
            }
        } else {
            self.above = 0;
        }
        Ok(Status {
            compensated: self.filtered,
            threshold: Wrench::from_array(threshold),
            in_contact: self.in_contact,
            event,
        })
    }
}
