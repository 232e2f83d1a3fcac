//! Collision detection from a base force/torque sensor: the compensated reading
//! `raw - bias - base_wrench(q, qd, qdd)` stays near zero unless something touches the robot.
//!
//! Per control cycle the monitor takes the raw wrench and the joint state, computes the
//! compensation itself (any generated robot type, through [`RobotDynamics`]), low-pass filters
//! the compensated wrench, and compares each axis with a threshold that grows with the
//! predicted dynamic wrench (inertial terms are the least certain part of a model). Debounce
//! and hysteresis keep single noisy samples from raising or clearing a contact. No allocation,
//! no panics: bad data is an error value and changes nothing.

use crate::{Axis, RobotDynamics, Wrench};
use dh_core::math::sqrt;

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
    /// Time constant, s, with which the bias follows the compensated wrench while nothing
    /// is touching the robot (no contact and no run above threshold), so that the sensor's
    /// slow drift does not add up after the tare; 0 keeps the tare's bias. A push that
    /// builds up over many time constants is taken for drift.
    pub bias_time_constant: f64,
    /// How long after its first sample a contact's impulse is integrated at most, s (see
    /// [`ContactImpulse`]): long enough for the position loops to bring the robot back to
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

impl core::error::Error for MonitorError {}

/// A contact was raised.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CollisionEvent {
    /// When the debounce completed, s.
    pub time: f64,
    /// The first sample of the run above threshold, s.
    pub onset: f64,
    /// The filtered compensated wrench at `time`, in {S}.
    pub wrench: Wrench,
    /// The axis furthest above its threshold (or nearest to it, when the axes together raised
    /// the contact: see [`MonitorConfig::combined_threshold`]).
    pub axis: Axis,
    /// |value| / threshold on that axis.
    pub ratio: f64,
}

/// What a contact gave the base, from the first sample of its run above threshold to the
/// last sample that was not quiet, at most [`MonitorConfig::impulse_window`] after the first.
///
/// Its wrench is the integral of the unfiltered compensated wrench (N*s and N*m*s, in {S}).
/// The base does not see the contact wrench itself while the contact accelerates the robot:
/// part of it goes into the robot's momentum, and reaches the base only as the servo brings
/// the robot back to its commanded motion. Integrated until then, the robot's momentum is what
/// it would have been without the contact, and the integral is the contact's impulse wrench,
/// whose line of action is the contact force's. So for impacts, and for any contact once it
/// has cleared, locate the contact with this rather than with a single sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactImpulse<const N: usize> {
    /// Time of the first sample of the run, s.
    pub start: f64,
    /// Time of the last sample integrated that was not quiet, s.
    pub end: f64,
    /// The integral of the compensated wrench from `start` to `end`.
    pub impulse: Wrench,
    /// The joint positions averaged with the compensated force's magnitude as weight: the
    /// pose at which to place the capsules.
    pub pose: [f64; N],
    /// Whether the contact has cleared (the integral is final; it also is once `end` is
    /// `impulse_window` after `start`).
    pub cleared: bool,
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

/// A contact's impulse starts this many samples before its run above threshold: the filter and
/// the threshold let the first milliseconds of a contact pass, and the momentum the robot took
/// then is handed to the base later like the rest.
const LEAD_SAMPLES: usize = 5;

/// Where the monitor is between samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Phase {
    /// Nothing above threshold: the bias follows slow drift.
    Quiet,
    /// This many samples in a row above threshold, fewer than the debounce.
    Rising { samples: u32 },
    /// A contact is raised; this many samples in a row have been quiet.
    Contact { quiet_samples: u32 },
}

/// Collision monitor for a robot model `R` (a generated type or a runtime model) with `N`
/// joints.
#[derive(Clone, Debug)]
pub struct CollisionMonitor<R, const N: usize> {
    robot: R,
    config: MonitorConfig,
    bias: Wrench,
    filtered: Wrench,
    last_time: Option<f64>,
    phase: Phase,
    /// First sample of the current (or last) run above threshold, s.
    onset: f64,
    impulse: [f64; 6],
    impulse_until_loud: [f64; 6],
    /// The last samples' compensated wrench times their time step, oldest first at `recent_next`.
    recent: [[f64; 6]; LEAD_SAMPLES],
    recent_next: usize,
    pose_sum: [f64; N],
    weight_sum: f64,
    last_loud: f64,
    has_contact: bool,
}

fn all_finite(values: &[f64]) -> bool {
    values.iter().all(|v| v.is_finite())
}

impl<R: RobotDynamics<N>, const N: usize> CollisionMonitor<R, N> {
    /// A monitor of `robot` (for a generated type, its unit value: `KukaKr1000Titan`).
    pub fn new(robot: R, config: MonitorConfig) -> Result<Self, MonitorError> {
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
        Ok(CollisionMonitor {
            robot,
            config,
            bias: Wrench::ZERO,
            filtered: Wrench::ZERO,
            last_time: None,
            phase: Phase::Quiet,
            onset: 0.0,
            impulse: [0.0; 6],
            impulse_until_loud: [0.0; 6],
            recent: [[0.0; 6]; LEAD_SAMPLES],
            recent_next: 0,
            pose_sum: [0.0; N],
            weight_sum: 0.0,
            last_loud: 0.0,
            has_contact: false,
        })
    }

    /// The model the monitor compensates with.
    pub fn robot(&self) -> &R {
        &self.robot
    }

    pub fn config(&self) -> &MonitorConfig {
        &self.config
    }

    /// The sensor bias taken by the last `tare`.
    pub fn bias(&self) -> Wrench {
        self.bias
    }

    pub fn in_contact(&self) -> bool {
        matches!(self.phase, Phase::Contact { .. })
    }

    /// The impulse of the active contact so far, or of the last one if none is active; `None`
    /// before the first contact and after a reset.
    pub fn contact_impulse(&self) -> Option<ContactImpulse<N>> {
        if !self.has_contact || self.weight_sum <= 0.0 {
            return None;
        }
        Some(ContactImpulse {
            start: self.onset,
            end: self.last_loud,
            impulse: Wrench::from_array(self.impulse_until_loud),
            pose: self.pose_sum.map(|p| p / self.weight_sum),
            cleared: !self.in_contact(),
        })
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
            let offset = (*raw - self.robot.gravity_wrench(q)).to_array();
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

    fn start_run(&mut self) {
        // The lead-in: the samples before this one (`accumulate` adds this one).
        let mut lead = [0.0; 6];
        for sample in &self.recent {
            for (l, x) in lead.iter_mut().zip(sample) {
                *l += x;
            }
        }
        self.impulse = lead;
        self.impulse_until_loud = [0.0; 6];
        self.pose_sum = [0.0; N];
        self.weight_sum = 0.0;
        self.has_contact = false;
    }

    fn accumulate(&mut self, compensated: &[f64; 6], dt: f64, q: &[f64; N], t: f64, quiet: bool) {
        if t - self.onset > self.config.impulse_window {
            return;
        }
        for (i, c) in self.impulse.iter_mut().zip(compensated) {
            *i += c * dt;
        }
        let weight = sqrt(
            compensated[0] * compensated[0]
                + compensated[1] * compensated[1]
                + compensated[2] * compensated[2],
        );
        for (p, x) in self.pose_sum.iter_mut().zip(q) {
            *p += weight * x;
        }
        self.weight_sum += weight;
        if !quiet {
            self.impulse_until_loud = self.impulse;
            self.last_loud = t;
        }
    }

    /// Forgets the filter state, the debounce counters and any active contact.
    pub fn reset(&mut self) {
        self.filtered = Wrench::ZERO;
        self.last_time = None;
        self.phase = Phase::Quiet;
        self.has_contact = false;
        self.recent = [[0.0; 6]; LEAD_SAMPLES];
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
        let predicted = self.robot.base_wrench(q, qd, qdd);
        let dynamic = (predicted - self.robot.gravity_wrench(q)).to_array();
        let compensated = (*raw - self.bias - predicted).to_array();
        let tau = self.config.filter_time_constant;
        // The filter starts from zero (what a tared sensor reads untouched), not from the first
        // sample: that would carry the full sensor noise into the first time constant.
        let gain = if tau == 0.0 { 1.0 } else { dt / (tau + dt) };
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
        let combined = sqrt(
            (0..6)
                .map(|k| (filtered[k] / threshold[k]) * (filtered[k] / threshold[k]))
                .sum::<f64>(),
        );
        let limit = self.config.combined_threshold;
        let above = ratio > 1.0 || (limit > 0.0 && combined > limit);
        let quiet = (0..6).all(|k| filtered[k].abs() < self.config.release_ratio * threshold[k]);
        let mut event = None;
        self.phase = match self.phase {
            Phase::Contact { quiet_samples } => {
                self.accumulate(&compensated, dt, q, t, quiet);
                let quiet_samples = if quiet { quiet_samples + 1 } else { 0 };
                if quiet_samples >= self.config.release_samples {
                    Phase::Quiet
                } else {
                    Phase::Contact { quiet_samples }
                }
            }
            phase if above => {
                let before = match phase {
                    Phase::Rising { samples } => samples,
                    _ => {
                        self.onset = t;
                        self.start_run();
                        0
                    }
                };
                self.accumulate(&compensated, dt, q, t, quiet);
                let samples = before + 1;
                if samples >= self.config.debounce_samples {
                    self.has_contact = true;
                    event = Some(CollisionEvent {
                        time: t,
                        onset: self.onset,
                        wrench: self.filtered,
                        axis: Axis::ALL[axis],
                        ratio,
                    });
                    Phase::Contact { quiet_samples: 0 }
                } else {
                    Phase::Rising { samples }
                }
            }
            _ => {
                let tau_bias = self.config.bias_time_constant;
                if tau_bias > 0.0 && dt > 0.0 {
                    let gain = dt / (tau_bias + dt);
                    let mut bias = self.bias.to_array();
                    for (b, x) in bias.iter_mut().zip(compensated) {
                        *b += gain * x;
                    }
                    self.bias = Wrench::from_array(bias);
                }
                Phase::Quiet
            }
        };
        self.recent[self.recent_next] = compensated.map(|c| c * dt);
        self.recent_next = (self.recent_next + 1) % LEAD_SAMPLES;
        Ok(Status {
            compensated: self.filtered,
            threshold: Wrench::from_array(threshold),
            in_contact: self.in_contact(),
            event,
        })
    }
}
