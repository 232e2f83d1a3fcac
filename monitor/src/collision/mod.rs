//! Collision detection from a base force/torque sensor: the compensated reading
//! `raw - bias - base_wrench(q, qd, qdd)` stays near zero unless something touches the robot.
//!
//! Per control cycle the monitor takes the raw wrench and the joint state, computes the
//! compensation itself (any robot model, through [`RobotDynamics`]), low-pass filters the
//! compensated wrench, and compares each axis with a threshold that grows with the predicted
//! dynamic wrench (inertial terms are the least certain part of a model). Debounce and
//! hysteresis keep single noisy samples from raising or clearing a contact.
//!
//! No allocation, no panics: bad data is an error value and changes nothing. A sample is
//! refused when an input is not finite or beyond its plausibility limit, and when anything
//! computed from it (compensation, thresholds, filter, bias, impulse) is not finite: the
//! sample is evaluated on a copy of the monitor's state, which replaces the state only when
//! every part of it is finite. So no sample can leave the monitor blind; [`CollisionMonitor::health`]
//! tells a controller whether it can detect right now.

mod config;
mod payload_change;
mod state;

pub use crate::error::{Input, MonitorError, Stage};
pub use config::{Limits, MonitorConfig};
pub use payload_change::{PayloadChangeConfig, PayloadPhase};

use crate::input::{check_input, timing, Timing};
use crate::{Axis, Payload, PayloadEstimate, PayloadEstimator, RobotDynamics, Wrench};
use payload_change::{PayloadChange, Watch};
use state::{Compensation, Reading, State};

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
    /// Time of the first sample of the run above threshold, s.
    pub start: f64,
    /// Time of the earliest sample integrated, s: the integral takes in up to 5 samples
    /// before `start` (what the filter and the threshold let pass first), fewer after a
    /// reset or a gap.
    pub integrated_from: f64,
    /// Time of the last sample integrated that was not quiet, s.
    pub end: f64,
    /// The integral of the compensated wrench over the samples from `integrated_from` to
    /// `end`, each times its step since the sample before.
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
    /// Where an announced payload change is (`None`: no change in progress).
    pub payload_change: Option<PayloadPhase>,
    /// Set on the sample that ends a payload change: the payload now compensated, estimated.
    pub payload_adopted: Option<PayloadEstimate>,
}

/// Whether the monitor can detect contacts right now, for a controller to poll.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Health {
    /// No bias yet: call [`CollisionMonitor::tare`] with the robot at rest.
    NotTared,
    /// Tared, but no sample accepted since the tare, a reset or a gap.
    WaitingForSamples,
    /// The last sample was accepted: contacts are being detected.
    Detecting,
    /// The last `consecutive` samples were refused: nothing is being detected until one is
    /// accepted again.
    Refusing { consecutive: u32 },
    /// A payload change was announced and is settling: nothing is being detected until
    /// [`PayloadChangeConfig::settle_time`] has passed and the first running estimate is made
    /// ([`PayloadChangeConfig::reestimate_samples`] samples later).
    SettlingPayload,
}

/// Collision monitor for a robot model `R` (a generated type or a runtime model) with `N`
/// joints.
#[derive(Clone, Debug)]
pub struct CollisionMonitor<R, const N: usize> {
    robot: R,
    config: MonitorConfig,
    state: State<N>,
    /// What the robot carries, compensated for.
    payload: Payload,
    change: Option<PayloadChange>,
    /// Samples refused in a row since the last accepted one (diagnostics only: detection
    /// never depends on it).
    refused_in_a_row: u32,
    /// A refused sample past the gap limit, until the next tells a lone outlier from a real
    /// gap (`input::timing`).
    gap_from: Option<f64>,
}

impl<R: RobotDynamics<N>, const N: usize> CollisionMonitor<R, N> {
    /// A monitor of `robot` (for a generated type, its unit value: `KukaKr1000Titan`).
    pub fn new(robot: R, config: MonitorConfig) -> Result<Self, MonitorError> {
        config.validate()?;
        Ok(CollisionMonitor {
            robot,
            config,
            state: State::new(),
            payload: Payload::NONE,
            change: None,
            refused_in_a_row: 0,
            gap_from: None,
        })
    }

    /// The model the monitor compensates with.
    pub fn robot(&self) -> &R {
        &self.robot
    }

    pub fn config(&self) -> &MonitorConfig {
        &self.config
    }

    /// The sensor bias: taken by the last `tare`, then following slow drift.
    pub fn bias(&self) -> Wrench {
        self.state.bias
    }

    pub fn in_contact(&self) -> bool {
        self.state.detector.in_contact()
    }

    /// Whether the monitor can detect contacts right now.
    pub fn health(&self) -> Health {
        let first_estimate = self.config.payload_change.reestimate_samples;
        let settling = match self.change.as_ref().map(|c| c.phase) {
            Some(PayloadPhase::Announced | PayloadPhase::Settling { .. }) => true,
            Some(PayloadPhase::Estimating { samples, .. }) => samples < first_estimate,
            None => false,
        };
        if !self.state.tared {
            Health::NotTared
        } else if settling {
            Health::SettlingPayload
        } else if self.refused_in_a_row > 0 {
            Health::Refusing {
                consecutive: self.refused_in_a_row,
            }
        } else if self.state.last_time.is_none() {
            Health::WaitingForSamples
        } else {
            Health::Detecting
        }
    }

    /// The impulse of the active contact so far, or of the last one if none is active; `None`
    /// before the first contact and after a reset.
    pub fn contact_impulse(&self) -> Option<ContactImpulse<N>> {
        self.state.run.contact_impulse(!self.in_contact())
    }

    /// The first input of a sample that is not finite or not plausible.
    fn check(&self, raw: &Wrench, joints: &[(&[f64; N], Input, f64)]) -> Result<(), MonitorError> {
        let limits = &self.config.limits;
        let wrench = raw.to_array();
        for (k, &v) in wrench.iter().enumerate() {
            let limit = if k < 3 { limits.force } else { limits.moment };
            if !v.is_finite() {
                return Err(MonitorError::NonFinite(Input::Wrench));
            }
            if v.abs() > limit {
                return Err(MonitorError::Implausible {
                    input: Input::Wrench,
                    value: v,
                    limit,
                });
            }
        }
        for &(values, input, limit) in joints {
            check_input(values, input, limit)?;
        }
        Ok(())
    }

    /// What the robot carries, as compensated for (the last one set or adopted).
    pub fn payload(&self) -> &Payload {
        &self.payload
    }

    /// Sets the payload the robot carries now, known exactly (a part from a catalogue, a tool
    /// change): compensated from the next sample on. Ends any announced change.
    pub fn set_payload(&mut self, payload: Payload) {
        self.payload = payload;
        self.change = None;
        self.state.filtered = Wrench::ZERO;
    }

    /// The controller announces a grasp or a release: the payload is about to change to one
    /// near `prior` (the part expected, or [`Payload::NONE`] for a release). The monitor lets
    /// the change settle, estimates the new payload from the motion that follows and adopts it
    /// (see [`PayloadChangeConfig`]); contacts are detected during the estimation.
    pub fn begin_payload_change(&mut self, prior: &Payload) {
        let estimator = PayloadEstimator::new(self.config.payload_change.estimator, prior);
        // The estimator's configuration was checked when the monitor was made.
        if let Ok(estimator) = estimator {
            self.change = Some(PayloadChange {
                prior: *prior,
                phase: PayloadPhase::Announced,
                estimator,
                running: *prior,
                estimate: None,
            });
        }
    }

    /// Where an announced payload change is, and the running estimate.
    pub fn payload_change(&self) -> Option<(PayloadPhase, Payload)> {
        self.change.as_ref().map(|c| (c.phase, c.running))
    }

    /// Ends an announced change now with the estimate so far (the controller knows the motion
    /// since has shown enough); `None` if no change is estimating.
    pub fn finish_payload_change(&mut self) -> Option<PayloadEstimate> {
        let change = self.change.as_ref()?;
        if !matches!(change.phase, PayloadPhase::Estimating { .. }) {
            return None;
        }
        let estimate = change.estimator.estimate().ok()?;
        self.payload = estimate.payload;
        self.change = None;
        self.state.filtered = Wrench::ZERO;
        Some(estimate)
    }

    /// Takes the sensor's bias with the robot at rest and untouched, carrying the current
    /// [`payload`](Self::payload): the mean of `raw - gravity_wrench(q)` over the samples. Resets the filter and any contact. Refused
    /// whole (nothing changes) if any sample is not finite or not plausible, or the mean is
    /// not finite.
    pub fn tare<'a>(
        &mut self,
        samples: impl IntoIterator<Item = (&'a Wrench, &'a [f64; N])>,
    ) -> Result<(), MonitorError> {
        let limits = self.config.limits;
        let mut sum = Wrench::ZERO;
        let mut count = 0usize;
        for (raw, q) in samples {
            self.check(raw, &[(q, Input::Position, limits.position)])?;
            sum += *raw - self.robot.gravity_wrench_with_payload(q, &self.payload);
            count += 1;
        }
        if count == 0 {
            return Err(MonitorError::NoTareSamples);
        }
        let bias = sum / count as f64;
        if !bias.is_finite() {
            return Err(MonitorError::NonFiniteResult(Stage::Bias));
        }
        self.state.bias = bias;
        self.state.tared = true;
        self.reset();
        Ok(())
    }

    /// Forgets the filter state, the debounce counters and any active contact.
    pub fn reset(&mut self) {
        self.state.reset();
        self.refused_in_a_row = 0;
        self.gap_from = None;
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
        let result = self.evaluate(t, raw, q, qd, qdd);
        match result {
            Ok(_) => self.refused_in_a_row = 0,
            Err(MonitorError::Gap { .. }) => {}
            Err(_) => self.refused_in_a_row = self.refused_in_a_row.saturating_add(1),
        }
        result
    }

    fn evaluate(
        &mut self,
        t: f64,
        raw: &Wrench,
        q: &[f64; N],
        qd: &[f64; N],
        qdd: &[f64; N],
    ) -> Result<Status, MonitorError> {
        self.check_sample(t, raw, q, qd, qdd)?;
        let dt = self.time_step(t)?;
        let settings = &self.config.payload_change;
        let compensation = match self.change.as_mut() {
            None => Compensation {
                payload: self.payload,
                threshold_scale: 1.0,
                extra_threshold: [0.0; 6],
                track_bias: true,
            },
            Some(change) => {
                let unbiased = *raw - self.state.bias;
                match change.watch(&self.robot, settings, t, &unbiased, (q, qd, qdd)) {
                    Watch::Nothing(phase) => return Ok(self.state.watch_nothing(t, phase)),
                    Watch::With(compensation) => compensation,
                }
            }
        };
        // On a copy: the sample is taken only if everything it produced is finite.
        let mut next = self.state;
        let reading = Reading {
            t,
            dt,
            raw,
            q,
            qd,
            qdd,
        };
        let mut status = next.step(&self.robot, &self.config, &compensation, &reading)?;
        if let Some(stage) = next.non_finite() {
            return Err(MonitorError::NonFiniteResult(stage));
        }
        self.state = next;
        if let Some(change) = self.change.as_mut() {
            let unbiased = *raw - self.state.bias;
            status.payload_adopted =
                change.observe(&self.robot, settings, &status, t, &unbiased, (q, qd, qdd));
            status.payload_change = Some(change.phase);
            if let Some(estimate) = status.payload_adopted {
                self.payload = estimate.payload;
                self.change = None;
                status.payload_change = None;
            }
        }
        Ok(status)
    }

    /// Every input of a sample finite and within its plausibility limit.
    fn check_sample(
        &self,
        t: f64,
        raw: &Wrench,
        q: &[f64; N],
        qd: &[f64; N],
        qdd: &[f64; N],
    ) -> Result<(), MonitorError> {
        let l = self.config.limits;
        check_input(&[t], Input::Time, l.time)?;
        self.check(
            raw,
            &[
                (q, Input::Position, l.position),
                (qd, Input::Velocity, l.velocity),
                (qdd, Input::Acceleration, l.acceleration),
            ],
        )
    }

    /// The step since the last accepted sample (zero for the first, and for the first after
    /// a real gap, where the state starts over).
    fn time_step(&mut self, t: f64) -> Result<f64, MonitorError> {
        let max = self.config.max_sample_gap;
        Ok(
            match timing(self.state.last_time, t, max, &mut self.gap_from)? {
                Timing::Next(dt) => dt,
                Timing::First => 0.0,
                Timing::Restart => {
                    self.state.reset();
                    0.0
                }
            },
        )
    }
}
