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

pub use crate::error::{Input, MonitorError, Stage};
pub use config::{Limits, MonitorConfig};
pub use payload_change::{PayloadChangeConfig, PayloadPhase};

use crate::detector::{Debounce, Detector, Sample};
use crate::input::{all_finite, check_input};
use crate::ring::Ring;
use crate::{Axis, Payload, PayloadEstimate, PayloadEstimator, RobotDynamics, Wrench};
use dh_core::math::sqrt;
use payload_change::{PayloadChange, Watch};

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

/// A contact's impulse starts this many samples before its run above threshold: the filter and
/// the threshold let the first milliseconds of a contact pass, and the momentum the robot took
/// then is handed to the base later like the rest.
const LEAD_SAMPLES: usize = 5;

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

/// Everything a sample changes, kept apart from the robot and the settings so that a sample
/// is evaluated on a copy and accepted only whole.
#[derive(Clone, Copy, Debug)]
struct State<const N: usize> {
    tared: bool,
    bias: Wrench,
    filtered: Wrench,
    last_time: Option<f64>,
    /// Debounce and hysteresis; while quiet, the bias follows slow drift.
    detector: Detector,
    /// First sample of the current (or last) run above threshold, s.
    onset: f64,
    impulse: [f64; 6],
    impulse_until_loud: [f64; 6],
    /// The last samples' compensated wrench times their time step, and their times (zero and
    /// infinite where no sample is held yet).
    recent: Ring<([f64; 6], f64), LEAD_SAMPLES>,
    /// The earliest sample in the current (or last) run's integral, s.
    integrated_from: f64,
    pose_sum: [f64; N],
    weight_sum: f64,
    last_loud: f64,
    has_contact: bool,
}

impl<const N: usize> State<N> {
    fn new() -> Self {
        State {
            tared: false,
            bias: Wrench::ZERO,
            filtered: Wrench::ZERO,
            last_time: None,
            detector: Detector::Quiet,
            onset: 0.0,
            impulse: [0.0; 6],
            impulse_until_loud: [0.0; 6],
            recent: Ring::new(([0.0; 6], f64::INFINITY)),
            integrated_from: 0.0,
            pose_sum: [0.0; N],
            weight_sum: 0.0,
            last_loud: 0.0,
            has_contact: false,
        }
    }

    /// The first part of the state that is not finite, if any.
    fn non_finite(&self) -> Option<Stage> {
        if !self.bias.is_finite() {
            return Some(Stage::Bias);
        }
        if !self.filtered.is_finite() {
            return Some(Stage::Filter);
        }
        let impulse_finite = all_finite(&self.impulse)
            && all_finite(&self.impulse_until_loud)
            && self.recent.slots().iter().all(|(r, _)| all_finite(r))
            && all_finite(&self.pose_sum)
            && self.weight_sum.is_finite();
        (!impulse_finite).then_some(Stage::Impulse)
    }

    /// A sample taken while nothing is watched (a payload change settling): the time moves on,
    /// the filter and any contact start afresh afterwards.
    fn watch_nothing(&mut self, t: f64, phase: PayloadPhase) -> Status {
        self.reset();
        self.last_time = Some(t);
        Status {
            compensated: Wrench::ZERO,
            threshold: Wrench::from([f64::INFINITY; 6]),
            in_contact: false,
            event: None,
            payload_change: Some(phase),
            payload_adopted: None,
        }
    }

    fn reset(&mut self) {
        self.filtered = Wrench::ZERO;
        self.last_time = None;
        self.detector = Detector::Quiet;
        self.has_contact = false;
        self.recent.clear();
    }

    fn start_run(&mut self) {
        // The lead-in: the samples before this one (`accumulate` adds this one).
        let mut lead = [0.0; 6];
        for (sample, _) in self.recent.slots() {
            for (l, x) in lead.iter_mut().zip(sample) {
                *l += x;
            }
        }
        self.impulse = lead;
        let times = self.recent.slots().iter().map(|(_, t)| *t);
        self.integrated_from = times.fold(self.onset, f64::min);
        self.impulse_until_loud = [0.0; 6];
        self.pose_sum = [0.0; N];
        self.weight_sum = 0.0;
        self.has_contact = false;
    }

    /// Adds a sample of a run to its impulse and pose (up to `window` after the onset).
    fn accumulate(&mut self, window: f64, compensated: &[f64; 6], r: &Reading<N>, quiet: bool) {
        if r.t - self.onset > window {
            return;
        }
        for (i, c) in self.impulse.iter_mut().zip(compensated) {
            *i += c * r.dt;
        }
        let weight = sqrt(
            compensated[0] * compensated[0]
                + compensated[1] * compensated[1]
                + compensated[2] * compensated[2],
        );
        for (p, x) in self.pose_sum.iter_mut().zip(r.q) {
            *p += weight * x;
        }
        self.weight_sum += weight;
        if !quiet {
            self.impulse_until_loud = self.impulse;
            self.last_loud = r.t;
        }
    }

    /// One sample on this state: compensated, filtered, judged against the thresholds, and
    /// handed to the detector.
    fn step<R: RobotDynamics<N>>(
        &mut self,
        robot: &R,
        config: &MonitorConfig,
        compensation: &Compensation,
        r: &Reading<N>,
    ) -> Result<Status, MonitorError> {
        let (compensated, dynamic) = self.compensate(robot, compensation, r)?;
        let filtered = self.filter(config, &compensated, r);
        let threshold = thresholds(config, compensation, &dynamic)?;
        let judged = Judgement::of(config, &filtered, &threshold);
        let event = self.detect(config, compensation, r, &compensated, &judged);
        self.recent.push((compensated.map(|c| c * r.dt), r.t));
        Ok(Status {
            compensated: self.filtered,
            threshold: Wrench::from_array(threshold),
            in_contact: self.detector.in_contact(),
            event,
            payload_change: None,
            payload_adopted: None,
        })
    }

    /// `raw - bias - base_wrench` and the predicted wrench's dynamic part (what motion adds to
    /// the static load), each `[fx, fy, fz, mx, my, mz]`.
    fn compensate<R: RobotDynamics<N>>(
        &self,
        robot: &R,
        compensation: &Compensation,
        r: &Reading<N>,
    ) -> Result<([f64; 6], [f64; 6]), MonitorError> {
        let (q, qd, qdd) = (r.q, r.qd, r.qdd);
        let payload = &compensation.payload;
        // Without a payload the plain functions: the same numbers, fewer operations.
        let (predicted, still) = if *payload == Payload::NONE {
            (robot.base_wrench(q, qd, qdd), robot.gravity_wrench(q))
        } else {
            (
                robot.base_wrench_with_payload(q, qd, qdd, payload),
                robot.gravity_wrench_with_payload(q, payload),
            )
        };
        let dynamic = (predicted - still).to_array();
        let compensated = (*r.raw - self.bias - predicted).to_array();
        if !all_finite(&compensated) || !all_finite(&dynamic) {
            return Err(MonitorError::NonFiniteResult(Stage::Compensation));
        }
        Ok((compensated, dynamic))
    }

    /// The first-order low-pass filter over the compensated wrench; the sample's time is the
    /// last one's from now on.
    fn filter(
        &mut self,
        config: &MonitorConfig,
        compensated: &[f64; 6],
        r: &Reading<N>,
    ) -> [f64; 6] {
        let (tau, dt) = (config.filter_time_constant, r.dt);
        // The filter starts from zero (what a tared sensor reads untouched), not from the first
        // sample: that would carry the full sensor noise into the first time constant.
        let gain = if tau == 0.0 { 1.0 } else { dt / (tau + dt) };
        let mut filtered = self.filtered.to_array();
        for (y, x) in filtered.iter_mut().zip(compensated) {
            *y += gain * (x - *y);
        }
        self.filtered = Wrench::from_array(filtered);
        self.last_time = Some(r.t);
        filtered
    }

    /// The detector's step and what it means here: a run's impulse and pose accumulated, a
    /// contact raised, or, while quiet, the bias following slow drift.
    fn detect(
        &mut self,
        config: &MonitorConfig,
        compensation: &Compensation,
        r: &Reading<N>,
        compensated: &[f64; 6],
        judged: &Judgement,
    ) -> Option<CollisionEvent> {
        let debounce = Debounce {
            raise: config.debounce_samples,
            release: config.release_samples,
        };
        let window = config.impulse_window;
        match self.detector.step(judged.above, judged.quiet, debounce) {
            Sample::Contact { .. } => self.accumulate(window, compensated, r, judged.quiet),
            Sample::Run { first, raised } => {
                if first {
                    self.onset = r.t;
                    self.start_run();
                }
                self.accumulate(window, compensated, r, judged.quiet);
                if raised {
                    self.has_contact = true;
                    return Some(CollisionEvent {
                        time: r.t,
                        onset: self.onset,
                        wrench: self.filtered,
                        axis: Axis::ALL[judged.axis],
                        ratio: judged.ratio,
                    });
                }
            }
            Sample::Quiet => {
                let tau_bias = config.bias_time_constant;
                if compensation.track_bias && tau_bias > 0.0 && r.dt > 0.0 {
                    let gain = r.dt / (tau_bias + r.dt);
                    let mut bias = self.bias.to_array();
                    for (b, x) in bias.iter_mut().zip(compensated) {
                        *b += gain * x;
                    }
                    self.bias = Wrench::from_array(bias);
                }
            }
        }
        None
    }
}

/// One sample as the monitor takes it: its time, the step since the last accepted one, the
/// raw wrench and the joint state.
#[derive(Clone, Copy)]
struct Reading<'a, const N: usize> {
    t: f64,
    dt: f64,
    raw: &'a Wrench,
    q: &'a [f64; N],
    qd: &'a [f64; N],
    qdd: &'a [f64; N],
}

/// Each axis's threshold: the configured level, grown with the predicted dynamic wrench
/// (inertial terms are the least certain part of a model) and by what the compensation adds.
fn thresholds(
    config: &MonitorConfig,
    compensation: &Compensation,
    dynamic: &[f64; 6],
) -> Result<[f64; 6], MonitorError> {
    let threshold: [f64; 6] = core::array::from_fn(|k| {
        let base = if k < 3 {
            config.force_threshold
        } else {
            config.moment_threshold
        };
        compensation.threshold_scale * (base + config.dynamic_fraction * dynamic[k].abs())
            + compensation.extra_threshold[k]
    });
    if !all_finite(&threshold) {
        return Err(MonitorError::NonFiniteResult(Stage::Threshold));
    }
    Ok(threshold)
}

/// The filtered wrench against the thresholds.
struct Judgement {
    /// The axis furthest above its threshold, and |value| / threshold there.
    axis: usize,
    ratio: f64,
    /// Above threshold: on one axis, or on all together ([`MonitorConfig::combined_threshold`]).
    above: bool,
    /// Below the release level on every axis.
    quiet: bool,
}

impl Judgement {
    fn of(config: &MonitorConfig, filtered: &[f64; 6], threshold: &[f64; 6]) -> Judgement {
        let (axis, ratio) = (0..6)
            .map(|k| (k, filtered[k].abs() / threshold[k]))
            .fold((0, 0.0), |best, x| if x.1 > best.1 { x } else { best });
        let combined = sqrt(
            (0..6)
                .map(|k| (filtered[k] / threshold[k]) * (filtered[k] / threshold[k]))
                .sum::<f64>(),
        );
        let limit = config.combined_threshold;
        Judgement {
            axis,
            ratio,
            above: ratio > 1.0 || (limit > 0.0 && combined > limit),
            quiet: (0..6).all(|k| filtered[k].abs() < config.release_ratio * threshold[k]),
        }
    }
}

/// What a sample is compensated and judged with.
struct Compensation {
    payload: Payload,
    threshold_scale: f64,
    /// Added to each axis's threshold.
    extra_threshold: [f64; 6],
    /// The bias follows drift only while the payload is known: during a change it would take
    /// up the payload's error.
    track_bias: bool,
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
        let s = &self.state;
        if !s.has_contact || s.weight_sum <= 0.0 {
            return None;
        }
        Some(ContactImpulse {
            start: s.onset,
            integrated_from: s.integrated_from,
            end: s.last_loud,
            impulse: Wrench::from_array(s.impulse_until_loud),
            pose: s.pose_sum.map(|p| p / s.weight_sum),
            cleared: !self.in_contact(),
        })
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
        if !t.is_finite() {
            return Err(MonitorError::NonFinite(Input::Time));
        }
        if t.abs() > l.time {
            return Err(MonitorError::Implausible {
                input: Input::Time,
                value: t,
                limit: l.time,
            });
        }
        self.check(
            raw,
            &[
                (q, Input::Position, l.position),
                (qd, Input::Velocity, l.velocity),
                (qdd, Input::Acceleration, l.acceleration),
            ],
        )
    }

    /// The step since the last accepted sample (zero for the first); a gap, either way,
    /// starts over.
    fn time_step(&mut self, t: f64) -> Result<f64, MonitorError> {
        let max = self.config.max_sample_gap;
        match self.state.last_time {
            // Far back in time: the clock restarted, or the last sample's time was wrong. Either
            // way no later sample would be newer, so start over, as after a gap.
            Some(last) if last - t > max => {
                self.state.reset();
                Err(MonitorError::Gap {
                    seconds: t - last,
                    max,
                })
            }
            Some(last) if t <= last => Err(MonitorError::NotNewer { last, now: t }),
            Some(last) if t - last > max => {
                self.state.reset();
                Err(MonitorError::Gap {
                    seconds: t - last,
                    max,
                })
            }
            Some(last) => Ok(t - last),
            None => Ok(0.0),
        }
    }
}
