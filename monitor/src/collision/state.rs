//! What a sample changes in the collision monitor, kept apart from the robot and the settings
//! so that a sample is evaluated on a copy and accepted only whole: the bias, the filter, the
//! detector, and a run's impulse and pose. One sample is compensated, filtered, judged against
//! the thresholds and handed to the detector ([`State::step`]).

use super::{CollisionEvent, MonitorConfig, MonitorError, PayloadPhase, Stage, Status};
use crate::contact_run::ContactRun;
use crate::detector::{Debounce, Detector, Sample};
use crate::input::all_finite;
use crate::judgement::Judgement;
use crate::{Axis, Payload, RobotDynamics, Wrench};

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
    /// The current (or last) run above threshold: its impulse and pose.
    pub(super) run: ContactRun<N>,
}

impl<const N: usize> State<N> {
    pub(super) fn new() -> Self {
        State {
            tared: false,
            bias: Wrench::ZERO,
            filtered: Wrench::ZERO,
            last_time: None,
            detector: Detector::Quiet,
            run: ContactRun::new(),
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
        (!self.run.is_finite()).then_some(Stage::Impulse)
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
        self.run.clear();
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
        let judged = Judgement::of(
            (config.release_ratio, config.combined_threshold),
            &filtered,
            &compensated,
            &threshold,
        );
        let event = self.detect(config, compensation, r, &compensated, &judged);
        self.run.remember(&compensated, (r.t, r.dt));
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
        let at = (r.t, r.dt);
        match self.detector.step(judged.above, judged.quiet, debounce) {
            Sample::Contact { .. } => {
                (self.run).accumulate(window, compensated, at, r.q, judged.quiet)
            }
            Sample::Run { first, raised } => {
                if first {
                    self.run.start(r.t);
                }
                (self.run).accumulate(window, compensated, at, r.q, judged.quiet);
                if raised {
                    self.run.raise();
                    return Some(CollisionEvent {
                        time: r.t,
                        onset: self.run.onset,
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
