//! Collision detection from the base force/torque sensor without accelerations: a momentum
//! observer on the base, as the [`JointMonitor`](crate::JointMonitor) is one on the joints.
//!
//! With `h = base_momentum(q, qd)` (the robot's linear momentum and its angular momentum about
//! the origin of {S}, in {S}), Newton and Euler for the whole robot give
//!
//! `dh/dt = gravity_wrench(q) - F + W_ext`
//!
//! where `F` is what the robot exerts on the sensor, as the sensor reads it (the sign of
//! `base_wrench`, which is `gravity_wrench - dh/dt` for any motion), and `W_ext` any other
//! wrench acting on the robot, taken about the origin of {S}: a contact. Over one sample step
//! the balance needs no acceleration:
//!
//! `W_ext dt = h_k - h_k-1 - (g_k + g_k-1)/2 dt + integral of (F - bias) over the step`
//!
//! The gravity wrench is taken by the trapezoidal rule (off by dt^2/12 times its second time
//! derivative, on average over the step). The sensor's integral is exact when each reading is
//! the sensor's mean over the step ([`SensorSampling::PeriodMean`]: a sensor that averages
//! over its sample period); for readings at the sample's instant it is taken by the
//! trapezoidal rule ([`SensorSampling::Instant`]), which is off by half of any jump of the
//! wrench at a sample (a drive torque switched there). The step estimate `w_k = W_ext` (the
//! external wrench's mean over the step) is filtered as the joint observer filters its own,
//! `r_k = r_k-1 + a (w_k - r_k-1)`, `a = K dt / (1 + K dt)`: the residual follows a step of the
//! external wrench as `1 - (1 - a)^k`, with the time constant 1/K.
//!
//! The residual has the sign and the point of the collision monitor's compensated wrench
//! (`raw - bias - base_wrench`): the wrench on the robot, about the origin of {S}, in {S}. Its
//! thresholds, debounce and hysteresis work as the collision monitor's (the same detector and
//! the same judgement of the six axes), and a contact's impulse
//! ([`BaseMomentumMonitor::contact_impulse`]) goes to [`fit_contact`](crate::fit_contact) as
//! the collision monitor's does. Here the impulse is the sum of the step estimates: the
//! contact's impulse itself, whatever the servo does, where the collision monitor's integral
//! becomes that only once the servo has handed the robot's momentum back to the base.
//!
//! # The velocity it needs
//!
//! `qd` must be the joint velocity at the instant of `q`. From encoders:
//!
//! - the central difference `(q_k+1 - q_k-1) / (2 dt)`, which is the velocity at `t_k` to
//!   `dt^2/6` of the third derivative: feed the monitor one sample late, with `t_k`, `q_k` and
//!   the reading of the step ending at `t_k`;
//! - the backward difference `(q_k - q_k-1) / dt` is the velocity half a step earlier: the
//!   momentum is off by `-dt/2 A(q) qdd` (`A`, the momentum per unit of joint velocity, so
//!   that this is `base_momentum(q, qdd)` times `-dt/2`), and the step estimates carry that
//!   error's rate of change. The lag `tau` of any velocity filter enters the same way, with
//!   `tau` for `dt/2`.
//!
//! Noise: an error `e` of the velocity is an error `A(q) e` of the momentum. The filter sums
//! the step estimates, whose sum telescopes to the momentum's change, so a momentum error that
//! changes from sample to sample reaches the residual about K times over. Positions off by
//! `sigma_q` (an encoder's resolution over sqrt(12)) give backward differences whose residual
//! noise is `sqrt(2) K |A_k| sigma_q / dt` RMS on each axis k, `|A_k|` the norm of that axis's
//! row of `A`: the gain K trades the delay 1/K against it.
//!
//! The same error discipline as the other monitors: no allocation, and a sample with a
//! non-finite or implausible input, a stale or late one, or one whose results are not finite,
//! is an error that changes nothing (a real gap restarts the observer).

mod config;

pub use config::{BaseMomentumConfig, SensorSampling};

use crate::contact_run::ContactRun;
use crate::detector::{Debounce, Detector, Sample};
use crate::error::{Input, MonitorError, Stage};
use crate::input::{all_finite, check_input, timing, Timing};
use crate::judgement::Judgement;
use crate::{Axis, CollisionEvent, ContactImpulse, Health, Payload, RobotDynamics, Wrench};
use dh_core::Momentum;

/// What one sample gave.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MomentumStatus {
    /// The estimated external wrench, filtered: on the robot, about the origin of {S}, in {S}
    /// (the sign of the collision monitor's compensated wrench).
    pub residual: Wrench,
    /// This step's own estimate, before the filter: the external wrench's mean over the step
    /// (zero on the first sample after a start).
    pub step_estimate: Wrench,
    /// The thresholds in force for this sample, per axis.
    pub threshold: Wrench,
    /// Whether a contact is active (raised and not yet cleared).
    pub in_contact: bool,
    /// Set on the sample that raises a contact; its `wrench` is the residual then.
    pub event: Option<CollisionEvent>,
    /// The external impulse since the observer started (`impulse_since`), N*s and N*m*s: the
    /// sum of the step estimates times their steps, unfiltered.
    pub impulse: Wrench,
    /// When the observer started (its first sample after creation, a tare, a reset, a gap or
    /// a payload change), s.
    pub impulse_since: f64,
}

/// The last accepted sample, as the next step's balance needs it.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Previous {
    t: f64,
    momentum: Momentum,
    gravity: Wrench,
    reading: Wrench,
}

/// Everything a sample changes, evaluated on a copy and kept only whole.
#[derive(Clone, Copy, Debug)]
struct State<const N: usize> {
    tared: bool,
    bias: Wrench,
    previous: Option<Previous>,
    residual: Wrench,
    detector: Detector,
    run: ContactRun<N>,
    impulse: Wrench,
    impulse_since: f64,
}

impl<const N: usize> State<N> {
    const NEW: Self = State {
        tared: false,
        bias: Wrench::ZERO,
        previous: None,
        residual: Wrench::ZERO,
        detector: Detector::Quiet,
        run: ContactRun::new(),
        impulse: Wrench::ZERO,
        impulse_since: 0.0,
    };

    /// The observer starts over at the next sample; the bias stays.
    fn restart(&mut self) {
        self.previous = None;
        self.residual = Wrench::ZERO;
        self.detector = Detector::Quiet;
        self.run.clear();
    }

    /// The first part of the state that is not finite, if any.
    fn non_finite(&self) -> Option<Stage> {
        if !self.bias.is_finite() {
            return Some(Stage::Bias);
        }
        let observer = self.residual.is_finite()
            && self.impulse.is_finite()
            && self.previous.is_none_or(|p| {
                p.momentum.is_finite() && p.gravity.is_finite() && p.reading.is_finite()
            });
        if !observer {
            return Some(Stage::Observer);
        }
        (!self.run.is_finite()).then_some(Stage::Impulse)
    }
}

/// Base momentum observer for a robot model `R` (a generated type or a runtime model) with `N`
/// joints: collisions from the base sensor, the encoders and the robot's momentum, without
/// accelerations.
#[derive(Clone, Debug)]
pub struct BaseMomentumMonitor<R, const N: usize> {
    robot: R,
    config: BaseMomentumConfig,
    payload: Payload,
    state: State<N>,
    /// Samples refused in a row since the last accepted one (diagnostics only).
    refused_in_a_row: u32,
    /// A refused sample past the gap limit, until the next tells a lone outlier from a real
    /// gap (`input::timing`).
    gap_from: Option<f64>,
}

impl<R: RobotDynamics<N>, const N: usize> BaseMomentumMonitor<R, N> {
    /// A monitor of `robot` (for a generated type, its unit value: `KukaKr1000Titan`).
    pub fn new(robot: R, config: BaseMomentumConfig) -> Result<Self, MonitorError> {
        config.validate()?;
        Ok(BaseMomentumMonitor {
            robot,
            config,
            payload: Payload::NONE,
            state: State::NEW,
            refused_in_a_row: 0,
            gap_from: None,
        })
    }

    /// The model the monitor observes with.
    pub fn robot(&self) -> &R {
        &self.robot
    }

    pub fn config(&self) -> &BaseMomentumConfig {
        &self.config
    }

    /// The sensor bias: taken by the last `tare`, then following slow drift.
    pub fn bias(&self) -> Wrench {
        self.state.bias
    }

    /// What the robot carries, as observed with.
    pub fn payload(&self) -> &Payload {
        &self.payload
    }

    /// Sets what the robot carries from the next sample on (its inertia enters the momentum,
    /// its weight the gravity wrench); the observer starts over there, since the balance
    /// across the change would hold the payload's momentum and weight.
    pub fn set_payload(&mut self, payload: Payload) {
        self.payload = payload;
        self.state.restart();
    }

    /// The estimated external wrench of the last accepted sample.
    pub fn residual(&self) -> Wrench {
        self.state.residual
    }

    pub fn in_contact(&self) -> bool {
        self.state.detector.in_contact()
    }

    /// Whether the monitor can detect contacts right now (never
    /// [`Health::SettlingPayload`]: payload changes are [`set_payload`](Self::set_payload)).
    pub fn health(&self) -> Health {
        if !self.state.tared {
            Health::NotTared
        } else if self.refused_in_a_row > 0 {
            Health::Refusing {
                consecutive: self.refused_in_a_row,
            }
        } else if self.state.previous.is_none() {
            Health::WaitingForSamples
        } else {
            Health::Detecting
        }
    }

    /// The impulse of the active contact so far, or of the last one if none is active: the
    /// step estimates integrated from up to 5 samples before the run above threshold until it
    /// is quiet again, at most [`BaseMomentumConfig::impulse_window`] after its onset, and the
    /// pose weighted by the estimated force. `None` before the first contact and after a
    /// reset.
    pub fn contact_impulse(&self) -> Option<ContactImpulse<N>> {
        self.state.run.contact_impulse(!self.in_contact())
    }

    /// Forgets the last sample, the filter, the debounce and any contact; the bias stays.
    pub fn reset(&mut self) {
        self.state.restart();
        self.refused_in_a_row = 0;
        self.gap_from = None;
    }

    /// Takes the sensor's bias with the robot at rest and untouched, carrying the current
    /// [`payload`](Self::payload): the mean of `raw - gravity_wrench(q)` over the samples.
    /// Resets the observer. Refused whole (nothing changes) if any sample is not finite or not
    /// plausible, or the mean is not finite.
    pub fn tare<'a>(
        &mut self,
        samples: impl IntoIterator<Item = (&'a Wrench, &'a [f64; N])>,
    ) -> Result<(), MonitorError> {
        let limits = self.config.limits;
        let mut sum = Wrench::ZERO;
        let mut count = 0usize;
        for (raw, q) in samples {
            check_reading(raw, &self.config)?;
            check_input(q, Input::Position, limits.position)?;
            sum += *raw - self.gravity(q);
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

    /// One sample: time `t` (s), joint positions `q` and velocities `qd` at that instant (see
    /// the module's documentation for the velocity), and the sensor's reading of the step
    /// ending at `t`, in {S}, as [`BaseMomentumConfig::sampling`] says (the mean over the step,
    /// or the reading at `t`). The first sample after a start only sets the observer's state.
    pub fn update(
        &mut self,
        t: f64,
        q: &[f64; N],
        qd: &[f64; N],
        reading: &Wrench,
    ) -> Result<MomentumStatus, MonitorError> {
        let result = self.evaluate(t, q, qd, reading);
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
        q: &[f64; N],
        qd: &[f64; N],
        reading: &Wrench,
    ) -> Result<MomentumStatus, MonitorError> {
        let (c, l) = (&self.config, &self.config.limits);
        check_input(&[t], Input::Time, l.time)?;
        check_reading(reading, c)?;
        check_input(q, Input::Position, l.position)?;
        check_input(qd, Input::Velocity, l.velocity)?;
        let last = self.state.previous.map(|p| p.t);
        let mut next = self.state;
        let dt = match timing(last, t, c.max_sample_gap, &mut self.gap_from)? {
            Timing::Next(dt) => dt,
            Timing::First => 0.0,
            Timing::Restart => {
                next.restart();
                0.0
            }
        };
        let (momentum, gravity) = match self.payload == Payload::NONE {
            // Without a payload the plain functions: the same numbers, fewer operations.
            true => (
                self.robot.base_momentum(q, qd),
                self.robot.gravity_wrench(q),
            ),
            false => (
                (self.robot).base_momentum_with_payload(q, qd, &self.payload),
                (self.robot).gravity_wrench_with_payload(q, &self.payload),
            ),
        };
        if !momentum.is_finite() || !gravity.is_finite() {
            return Err(MonitorError::NonFiniteResult(Stage::Observer));
        }
        let now = Previous {
            t,
            momentum,
            gravity,
            reading: *reading,
        };
        let status = match next.previous {
            Some(before) => next.step(c, &before, &now, dt, q),
            None => next.start(c, t),
        };
        next.previous = Some(now);
        if let Some(stage) = next.non_finite() {
            return Err(MonitorError::NonFiniteResult(stage));
        }
        if !all_finite(&status.threshold.to_array()) {
            return Err(MonitorError::NonFiniteResult(Stage::Threshold));
        }
        self.state = next;
        Ok(status)
    }

    fn gravity(&self, q: &[f64; N]) -> Wrench {
        match self.payload == Payload::NONE {
            true => self.robot.gravity_wrench(q),
            false => self.robot.gravity_wrench_with_payload(q, &self.payload),
        }
    }
}

/// Each component of a reading finite and within the sensor's range.
fn check_reading(reading: &Wrench, config: &BaseMomentumConfig) -> Result<(), MonitorError> {
    let (force, moment) = (config.limits.force, config.limits.moment);
    check_input(reading.force.as_slice(), Input::Wrench, force)?;
    check_input(reading.moment.as_slice(), Input::Wrench, moment)
}

impl<const N: usize> State<N> {
    /// The first sample after a start: the impulse counts from here; nothing is judged.
    fn start(&mut self, c: &BaseMomentumConfig, t: f64) -> MomentumStatus {
        (self.impulse, self.impulse_since) = (Wrench::ZERO, t);
        MomentumStatus {
            residual: self.residual,
            step_estimate: Wrench::ZERO,
            threshold: thresholds(c, &Wrench::ZERO),
            in_contact: self.detector.in_contact(),
            event: None,
            impulse: self.impulse,
            impulse_since: self.impulse_since,
        }
    }

    /// One step of the balance from `before` to `now`, filtered, judged and handed to the
    /// detector.
    fn step(
        &mut self,
        c: &BaseMomentumConfig,
        before: &Previous,
        now: &Previous,
        dt: f64,
        q: &[f64; N],
    ) -> MomentumStatus {
        // The mean rate of change of the momentum over the step, and the sensor's mean.
        let rate = before.momentum.rate_over(&now.momentum, dt);
        let sensed = match c.sampling {
            SensorSampling::PeriodMean => now.reading,
            SensorSampling::Instant => (now.reading + before.reading) * 0.5,
        };
        let weight = (now.gravity + before.gravity) * 0.5;
        let estimate = rate - weight + (sensed - self.bias);
        let a = c.gain * dt / (1.0 + c.gain * dt);
        self.residual += (estimate - self.residual) * a;
        self.impulse += estimate * dt;
        let threshold = thresholds(c, &rate);
        let (residual, sample) = (self.residual.to_array(), estimate.to_array());
        let judged = Judgement::of(
            (c.release_ratio, c.combined_threshold),
            &residual,
            &sample,
            &threshold.to_array(),
        );
        let event = self.detect(c, &judged, &sample, (now.t, dt), q);
        self.run.remember(&sample, (now.t, dt));
        MomentumStatus {
            residual: self.residual,
            step_estimate: estimate,
            threshold,
            in_contact: self.detector.in_contact(),
            event,
            impulse: self.impulse,
            impulse_since: self.impulse_since,
        }
    }

    /// The detector's step and what it means here: a run's impulse and pose accumulated, a
    /// contact raised, or, while quiet, the bias following slow drift.
    fn detect(
        &mut self,
        c: &BaseMomentumConfig,
        judged: &Judgement,
        sample: &[f64; 6],
        (t, dt): (f64, f64),
        q: &[f64; N],
    ) -> Option<CollisionEvent> {
        let debounce = Debounce {
            raise: c.debounce_samples,
            release: c.release_samples,
        };
        let window = c.impulse_window;
        match self.detector.step(judged.above, judged.quiet, debounce) {
            Sample::Contact { .. } => {
                (self.run).accumulate(window, sample, (t, dt), q, judged.quiet)
            }
            Sample::Run { first, raised } => {
                if first {
                    self.run.start(t);
                }
                (self.run).accumulate(window, sample, (t, dt), q, judged.quiet);
                if raised {
                    self.run.raise();
                    return Some(CollisionEvent {
                        time: t,
                        onset: self.run.onset,
                        wrench: self.residual,
                        axis: Axis::ALL[judged.axis],
                        ratio: judged.ratio,
                    });
                }
            }
            Sample::Quiet => {
                let tau = c.bias_time_constant;
                if tau > 0.0 {
                    let gain = dt / (tau + dt);
                    self.bias += Wrench::from_array(*sample) * gain;
                }
            }
        }
        None
    }
}

/// Each axis's threshold: the configured level, grown with the momentum's mean rate of change
/// over the step (what the motion costs the base; model errors grow with it).
fn thresholds(c: &BaseMomentumConfig, rate: &Wrench) -> Wrench {
    Wrench::from_array(core::array::from_fn(|k| {
        let base = match k < 3 {
            true => c.force_threshold,
            false => c.moment_threshold,
        };
        base + c.dynamic_fraction * rate[k].abs()
    }))
}
