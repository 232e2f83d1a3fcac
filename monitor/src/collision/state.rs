//! What a sample changes in the collision monitor, kept apart from the robot and the settings
//! so that a sample is evaluated on a copy and accepted only whole: the bias, the filter, the
//! detector, and a run's impulse and pose. One sample is compensated, filtered, judged against
//! the thresholds and handed to the detector ([`State::step`]).

use super::{CollisionEvent, MonitorConfig, MonitorError, PayloadPhase, Stage, Status};
use crate::detector::{Debounce, Detector, Sample};
use crate::input::all_finite;
use crate::ring::Ring;
use crate::{Axis, Payload, RobotDynamics, Wrench};
use dh_core::math::sqrt;

/// A contact's impulse starts this many samples before its run above threshold: the filter and
/// the threshold let the first milliseconds of a contact pass, and the momentum the robot took
/// then is handed to the base later like the rest.
const LEAD_SAMPLES: usize = 5;

/// Everything a sample changes, kept apart from the robot and the settings so that a sample
/// is evaluated on a copy and accepted only whole.
#[derive(Clone, Copy, Debug)]
pub(super) struct State<const N: usize> {
    pub(super) tared: bool,
    pub(super) bias: Wrench,
    pub(super) filtered: Wrench,
    pub(super) last_time: Option<f64>,
    /// Debounce and hysteresis; while quiet, the bias follows slow drift.
    pub(super) detector: Detector,
    /// First sample of the current (or last) run above threshold, s.
    pub(super) onset: f64,
    pub(super) impulse: [f64; 6],
    pub(super) impulse_until_loud: [f64; 6],
    /// The last samples' compensated wrench times their time step, and their times (zero and
    /// infinite where no sample is held yet).
    pub(super) recent: Ring<([f64; 6], f64), LEAD_SAMPLES>,
    /// The earliest sample in the current (or last) run's integral, s.
    pub(super) integrated_from: f64,
    pub(super) pose_sum: [f64; N],
    pub(super) weight_sum: f64,
    pub(super) last_loud: f64,
    pub(super) has_contact: bool,
}

impl<const N: usize> State<N> {
    pub(super) fn new() -> Self {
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
    pub(super) fn non_finite(&self) -> Option<Stage> {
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
    pub(super) fn watch_nothing(&mut self, t: f64, phase: PayloadPhase) -> Status {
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

    pub(super) fn reset(&mut self) {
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
    pub(super) fn step<R: RobotDynamics<N>>(
        &mut self,
        robot: &R,
        config: &MonitorConfig,
        compensation: &Compensation,
        r: &Reading<N>,
    ) -> Result<Status, MonitorError> {
        let (compensated, dynamic) = self.compensate(robot, compensation, r)?;
        let filtered = self.filter(config, &compensated, r);
        let threshold = thresholds(config, compensation, &dynamic)?;
        let judged = Judgement::of(config, &filtered, &compensated, &threshold);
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
pub(super) struct Reading<'a, const N: usize> {
    pub(super) t: f64,
    pub(super) dt: f64,
    pub(super) raw: &'a Wrench,
    pub(super) q: &'a [f64; N],
    pub(super) qd: &'a [f64; N],
    pub(super) qdd: &'a [f64; N],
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
    /// `filtered` is judged; `sample` (this sample's own compensated wrench) must be loud too,
    /// at least at the release level on some axis, for the sample to count as above: the
    /// filter spreads one outlier over the samples after it (140 N made 47, 31 and 21 N with
    /// the defaults, three samples above 20 N), but those samples' own readings are quiet.
    fn of(
        config: &MonitorConfig,
        filtered: &[f64; 6],
        sample: &[f64; 6],
        threshold: &[f64; 6],
    ) -> Judgement {
        let release = config.release_ratio;
        let loud = (0..6).any(|k| sample[k].abs() >= release * threshold[k]);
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
            above: loud && (ratio > 1.0 || (limit > 0.0 && combined > limit)),
            quiet: (0..6).all(|k| filtered[k].abs() < release * threshold[k]),
        }
    }
}

/// What a sample is compensated and judged with.
pub(super) struct Compensation {
    pub(super) payload: Payload,
    pub(super) threshold_scale: f64,
    /// Added to each axis's threshold.
    pub(super) extra_threshold: [f64; 6],
    /// The bias follows drift only while the payload is known: during a change it would take
    /// up the payload's error.
    pub(super) track_bias: bool,
}
