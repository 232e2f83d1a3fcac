//! Collision detection from the drives' torques: a generalised-momentum observer (De Luca et
//! al.) estimates the joint torque of any external contact, `tau_ext = J^T F`, from the joint
//! state and the torque the drives apply (motor current times torque constant).
//!
//! With `p = M(q) qd`, the dynamics `M qdd + h(q, qd) + friction(qd) = tau + tau_ext` give
//! `dp/dt = tau + tau_ext - h - friction + dM/dt qd`. The observer integrates that balance and
//! filters what it leaves unexplained, `r' = K (tau_ext - r)`: no acceleration is needed. Per
//! sample step it takes the balance with the trapezoidal rule, which turns `dM/dt qd` into
//! the mean mass matrix times the velocity change:
//!
//! `tau_ext dt ~ (M_k + M_k-1)/2 (qd_k - qd_k-1) + ((h + friction)_k + (h + friction)_k-1)/2 dt - tau_k-1 dt`
//!
//! (the drive torque of a sample is held over the step after it), then filters it with
//! `r_k = r_k-1 + a (tau_ext - r_k-1)`, `a = K dt / (1 + K dt)`. A contact on link i shows on
//! joints 1..i only (`J`'s columns beyond i are zero): the last joint whose residual responds
//! is the touched link. Friction is in the drive torque though the base sensor never sees it:
//! [`JointMonitor::with_drives`] takes it, and the rotors' armature (in the momentum, `M +
//! diag(armature)`), from the robot file's drive model through `drive_torques`;
//! [`identify_friction`] estimates it from contact-free motion with the same balance where the
//! file has none.
//!
//! The same error discipline as the [`CollisionMonitor`](crate::CollisionMonitor): no
//! allocation, and a sample with a non-finite or implausible input, a stale or late one, or
//! one whose results are not finite, is an error that changes nothing (a real gap restarts the
//! observer).

use crate::detector::{validate_debounce, Debounce, Detector, Sample};
use crate::error::{Input, MonitorError, Stage};
use crate::input::{check_input, timing, Timing};
use crate::{FrictionError, FrictionEstimator, JointFriction, Payload, RobotDynamics};

/// Settings of a [`JointMonitor`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointMonitorConfig<const N: usize> {
    /// The observer's gain K, 1/s: its residual follows the external torque with the time
    /// constant 1/K.
    pub gain: f64,
    /// Threshold on each joint's residual, N*m (N for prismatic joints).
    pub threshold: [f64; N],
    /// Each joint's threshold grows by this fraction of its drive torque's magnitude (the
    /// model's and the friction's errors grow with the torque).
    pub torque_fraction: f64,
    /// Samples in a row above threshold before a contact is raised.
    pub debounce_samples: u32,
    /// A contact clears after this many samples in a row with every joint below
    /// `release_ratio` times its threshold.
    pub release_samples: u32,
    pub release_ratio: f64,
    /// A joint's residual responds to a contact (for isolating the link) once it has reached
    /// this fraction of its threshold since the contact's onset.
    pub isolation_ratio: f64,
    /// Largest accepted time step between samples, s.
    pub max_sample_gap: f64,
    /// |t|, s; |q|, rad or m; |qd|, rad/s or m/s; |tau|, N*m or N: larger values are refused.
    pub max_time: f64,
    pub max_position: f64,
    pub max_velocity: f64,
    pub max_torque: f64,
}

impl<const N: usize> Default for JointMonitorConfig<N> {
    fn default() -> Self {
        JointMonitorConfig {
            gain: 50.0,
            threshold: [20.0; N],
            torque_fraction: 0.01,
            debounce_samples: 2,
            release_samples: 50,
            release_ratio: 0.5,
            isolation_ratio: 0.5,
            max_sample_gap: 0.01,
            max_time: 1e12,
            max_position: 1e3,
            max_velocity: 1e2,
            max_torque: 1e8,
        }
    }
}

impl<const N: usize> JointMonitorConfig<N> {
    /// Every setting in range, or the first that is not.
    pub fn validate(&self) -> Result<(), MonitorError> {
        let positive = |v: f64| v.is_finite() && v > 0.0;
        if !positive(self.gain) {
            return Err(MonitorError::InvalidConfig("gain must be > 0"));
        }
        if !self.threshold.iter().all(|&t| positive(t)) {
            return Err(MonitorError::InvalidConfig("every threshold must be > 0"));
        }
        if !(self.torque_fraction.is_finite() && self.torque_fraction >= 0.0) {
            return Err(MonitorError::InvalidConfig("torque_fraction must be >= 0"));
        }
        validate_debounce(
            self.debounce_samples,
            self.release_samples,
            self.release_ratio,
        )?;
        if !(self.isolation_ratio > 0.0 && self.isolation_ratio <= 1.0) {
            return Err(MonitorError::InvalidConfig(
                "isolation_ratio must be in (0, 1]",
            ));
        }
        let limits = [
            self.max_sample_gap,
            self.max_time,
            self.max_position,
            self.max_velocity,
            self.max_torque,
        ];
        if !limits.iter().all(|&v| positive(v)) {
            return Err(MonitorError::InvalidConfig(
                "max_sample_gap and every limit must be > 0",
            ));
        }
        Ok(())
    }
}

/// A contact raised by the joint residual.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointEvent {
    /// When the debounce completed, s.
    pub time: f64,
    /// The first sample of the run above threshold, s.
    pub onset: f64,
    /// The joint furthest above its threshold (0-based).
    pub joint: usize,
    /// |residual| / threshold on that joint.
    pub ratio: f64,
}

/// What one sample gave.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointStatus<const N: usize> {
    /// The estimated external joint torque, N*m (N).
    pub residual: [f64; N],
    /// The thresholds in force for this sample.
    pub threshold: [f64; N],
    pub in_contact: bool,
    /// Set on the sample that raises a contact.
    pub event: Option<JointEvent>,
    /// The external torque's impulse since the observer started, N*m*s (N*s): the sum of its
    /// per-step estimates, unfiltered. Over a contact it is what the joints saw of
    /// `J^T (the contact's impulse)`; [`ImpulseHistory`](crate::ImpulseHistory) takes it over
    /// a base contact's interval.
    pub impulse: [f64; N],
    /// When the observer started (its first sample after creation, a reset, a gap or a payload
    /// change), s: `impulse` counts from there.
    pub impulse_since: f64,
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct Previous<const N: usize> {
    t: f64,
    mass: [[f64; N]; N],
    qd: [f64; N],
    /// h + friction at the sample.
    load: [f64; N],
    tau: [f64; N],
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct State<const N: usize> {
    previous: Option<Previous<N>>,
    residual: [f64; N],
    /// Debounce and hysteresis on the residual.
    detector: Detector,
    onset: f64,
    /// Per joint, the largest |residual| / threshold since the onset of the last contact.
    peak_ratio: [f64; N],
    impulse: [f64; N],
    impulse_since: f64,
}

impl<const N: usize> State<N> {
    const NEW: Self = State {
        previous: None,
        residual: [0.0; N],
        detector: Detector::Quiet,
        onset: 0.0,
        peak_ratio: [0.0; N],
        impulse: [0.0; N],
        impulse_since: 0.0,
    };
}

/// The external torque impulse over one sample step by the trapezoidal momentum balance (see
/// the module's documentation); `load` is h + friction at each end.
fn external_impulse<const N: usize>(
    before: &Previous<N>,
    mass: &[[f64; N]; N],
    qd: &[f64; N],
    load: &[f64; N],
    dt: f64,
) -> [f64; N] {
    core::array::from_fn(|i| {
        let mut momentum = 0.0;
        for j in 0..N {
            momentum += 0.5 * (mass[i][j] + before.mass[i][j]) * (qd[j] - before.qd[j]);
        }
        momentum + (0.5 * (load[i] + before.load[i]) - before.tau[i]) * dt
    })
}

/// Collision monitor on the drives' torques for a robot model `R` with `N` joints.
#[derive(Clone, Debug)]
pub struct JointMonitor<R, const N: usize> {
    robot: R,
    config: JointMonitorConfig<N>,
    friction: JointFriction<N>,
    /// Each joint's armature, where the drive model is the robot file's: the load is then
    /// `drive_torques(q, qd, 0)` (bias and the file's friction) and the momentum
    /// `(M + diag(armature)) qd`.
    file_drives: Option<[f64; N]>,
    payload: Payload,
    state: State<N>,
    /// A refused sample past the gap limit, until the next tells a lone outlier from a real
    /// gap (`input::timing`).
    gap_from: Option<f64>,
}

impl<R: RobotDynamics<N>, const N: usize> JointMonitor<R, N> {
    /// A monitor of `robot` whose joints have `friction` (from [`identify_friction`], or
    /// [`JointFriction::NONE`]).
    pub fn new(
        robot: R,
        config: JointMonitorConfig<N>,
        friction: JointFriction<N>,
    ) -> Result<Self, MonitorError> {
        config.validate()?;
        Ok(JointMonitor {
            robot,
            config,
            friction,
            file_drives: None,
            payload: Payload::NONE,
            state: State::NEW,
            gap_from: None,
        })
    }

    /// A monitor of `robot` with its robot file's drive model (format 1.2: armature and
    /// friction): what a robot identified from its joint torques (`dh identify`) carries. The
    /// armature, constant, is read once from `drive_torques` (its qdd coefficient beyond
    /// `joint_torques`', at rest).
    pub fn with_drives(robot: R, config: JointMonitorConfig<N>) -> Result<Self, MonitorError> {
        let zero = [0.0; N];
        // At rest the drives add their friction's offset; a unit acceleration adds the armature.
        let (drive_at_rest, links_at_rest) = (
            robot.drive_torques(&zero, &zero, &zero),
            robot.joint_torques(&zero, &zero, &zero),
        );
        let armature: [f64; N] = core::array::from_fn(|i| {
            let mut unit = [0.0; N];
            unit[i] = 1.0;
            (robot.drive_torques(&zero, &zero, &unit)[i] - drive_at_rest[i])
                - (robot.joint_torques(&zero, &zero, &unit)[i] - links_at_rest[i])
        });
        if !armature.iter().all(|a| a.is_finite() && *a >= -1e-9) {
            return Err(MonitorError::NonFiniteResult(Stage::Observer));
        }
        let mut monitor = JointMonitor::new(robot, config, JointFriction::NONE)?;
        monitor.file_drives = Some(armature.map(|a| a.max(0.0)));
        Ok(monitor)
    }

    /// Each joint's armature where the monitor uses the file's drive model.
    pub fn armature(&self) -> Option<[f64; N]> {
        self.file_drives
    }

    pub fn config(&self) -> &JointMonitorConfig<N> {
        &self.config
    }

    pub fn friction(&self) -> &JointFriction<N> {
        &self.friction
    }

    /// Sets what the robot carries from the next sample on (its inertia enters the momentum).
    pub fn set_payload(&mut self, payload: Payload) {
        self.payload = payload;
        // The momentum balance across the change would hold the payload's momentum.
        self.state.previous = None;
        self.state.residual = [0.0; N];
    }

    /// The estimated external joint torque of the last accepted sample.
    pub fn residual(&self) -> [f64; N] {
        self.state.residual
    }

    pub fn in_contact(&self) -> bool {
        self.state.detector.in_contact()
    }

    /// The link the last contact touched (0-based, joint i moves link i + 1): the last joint
    /// whose residual has reached [`JointMonitorConfig::isolation_ratio`] of its threshold
    /// since the contact's onset. `None` before the first contact.
    pub fn isolated_link(&self) -> Option<usize> {
        let ratio = self.config.isolation_ratio;
        self.state.peak_ratio.iter().rposition(|&r| r >= ratio)
    }

    /// Forgets the last sample and any contact: the next sample starts the observer again.
    pub fn reset(&mut self) {
        self.state = State::NEW;
        self.gap_from = None;
    }

    /// One sample: time, joint positions and velocities, and the torque the drives apply from
    /// now over the next step.
    pub fn update(
        &mut self,
        t: f64,
        q: &[f64; N],
        qd: &[f64; N],
        tau: &[f64; N],
    ) -> Result<JointStatus<N>, MonitorError> {
        let c = &self.config;
        check_input(&[t], Input::Time, c.max_time)?;
        for (values, input, limit) in [
            (q, Input::Position, c.max_position),
            (qd, Input::Velocity, c.max_velocity),
            (tau, Input::Torque, c.max_torque),
        ] {
            check_input(values, input, limit)?;
        }
        let last = self.state.previous.map(|p| p.t);
        let dt = match timing(last, t, c.max_sample_gap, &mut self.gap_from)? {
            Timing::Next(dt) => dt,
            Timing::First => 0.0,
            Timing::Restart => {
                self.state = State::NEW;
                0.0
            }
        };
        let mut mass = self.robot.mass_matrix_with_payload(q, &self.payload);
        let load: [f64; N] = match &self.file_drives {
            Some(armature) => {
                for (i, a) in armature.iter().enumerate() {
                    mass[i][i] += a;
                }
                self.robot
                    .drive_torques_with_payload(q, qd, &[0.0; N], &self.payload)
            }
            None => {
                let bias = self.robot.bias_torques_with_payload(q, qd, &self.payload);
                let friction = self.friction.torque(qd);
                core::array::from_fn(|i| bias[i] + friction[i])
            }
        };
        let threshold: [f64; N] =
            core::array::from_fn(|i| c.threshold[i] + c.torque_fraction * tau[i].abs());
        let mut next = self.state;
        if let Some(before) = &self.state.previous {
            let impulse = external_impulse(before, &mass, qd, &load, dt);
            let a = c.gain * dt / (1.0 + c.gain * dt);
            for ((r, sum), i) in next.residual.iter_mut().zip(&mut next.impulse).zip(impulse) {
                *r += a * (i / dt - *r);
                *sum += i;
            }
        } else {
            (next.impulse, next.impulse_since) = ([0.0; N], t);
        }
        let event = next.detect(t, &threshold, c);
        let finite = next
            .residual
            .iter()
            .chain(&next.impulse)
            .all(|v| v.is_finite())
            && mass.iter().flatten().chain(&load).all(|v| v.is_finite());
        if !finite {
            return Err(MonitorError::NonFiniteResult(Stage::Observer));
        }
        next.previous = Some(Previous {
            t,
            mass,
            qd: *qd,
            load,
            tau: *tau,
        });
        self.state = next;
        Ok(JointStatus {
            residual: next.residual,
            threshold,
            in_contact: next.detector.in_contact(),
            event,
            impulse: next.impulse,
            impulse_since: next.impulse_since,
        })
    }
}

impl<const N: usize> State<N> {
    /// Debounce and hysteresis on the residual against the thresholds.
    fn detect(
        &mut self,
        t: f64,
        threshold: &[f64; N],
        c: &JointMonitorConfig<N>,
    ) -> Option<JointEvent> {
        let ratios: [f64; N] = core::array::from_fn(|i| self.residual[i].abs() / threshold[i]);
        let (joint, ratio) = ratios
            .iter()
            .copied()
            .enumerate()
            .fold(
                (0, 0.0),
                |best, (i, r)| if r > best.1 { (i, r) } else { best },
            );
        let debounce = Debounce {
            raise: c.debounce_samples,
            release: c.release_samples,
        };
        let quiet = ratio < c.release_ratio;
        let raised = match self.detector.step(ratio > 1.0, quiet, debounce) {
            Sample::Quiet => return None,
            Sample::Contact { .. } => false,
            Sample::Run { first, raised } => {
                if first {
                    self.onset = t;
                    self.peak_ratio = [0.0; N];
                }
                raised
            }
        };
        for (peak, r) in self.peak_ratio.iter_mut().zip(ratios) {
            *peak = peak.max(r);
        }
        if !raised {
            return None;
        }
        Some(JointEvent {
            time: t,
            onset: self.onset,
            joint,
            ratio,
        })
    }
}

/// One contact-free sample for [`identify_friction`]: time, joint positions and velocities,
/// and the drive torque applied from then over the next step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriveSample<'a, const N: usize> {
    pub t: f64,
    pub q: &'a [f64; N],
    pub qd: &'a [f64; N],
    pub tau: &'a [f64; N],
}

/// Viscous and Coulomb friction per joint from contact-free motion (samples in time order,
/// steps at most `max_step` s): what the drives spent beyond the rigid-body dynamics of
/// `robot` carrying `payload`, by the joint monitor's own momentum balance (no accelerations
/// needed), fitted over windows of `window` steps. Every joint must have moved both ways at
/// several speeds. A step that is not newer or longer than `max_step` starts over from its
/// sample (a gap in the log); a non-finite input is an error.
pub fn identify_friction<'a, R: RobotDynamics<N>, const N: usize>(
    robot: &R,
    payload: &Payload,
    samples: impl IntoIterator<Item = DriveSample<'a, N>>,
    smooth: f64,
    window: u32,
    max_step: f64,
) -> Result<JointFriction<N>, FrictionError> {
    let mut estimator = FrictionEstimator::new(smooth, window)?;
    let mut previous: Option<Previous<N>> = None;
    for s in samples {
        let mass = robot.mass_matrix_with_payload(s.q, payload);
        let load = robot.bias_torques_with_payload(s.q, s.qd, payload);
        if let Some(before) = previous.filter(|p| s.t > p.t && s.t - p.t <= max_step) {
            let dt = s.t - before.t;
            // The rigid-body balance leaves -friction's impulse: what the drives spent on it.
            let spent = external_impulse(&before, &mass, s.qd, &load, dt).map(|v| -v);
            estimator.add_step(&spent, &before.qd, s.qd, dt)?;
        }
        previous = Some(Previous {
            t: s.t,
            mass,
            qd: *s.qd,
            load,
            tau: *s.tau,
        });
    }
    estimator.estimate()
}
