//! The drives' side of fused detection on `validation/collision/drives/` (joint friction in the
//! simulated robot, the drive torques logged), measured by [`DriveMeasurement`] (torque noise
//! of 0.5 % of each joint's peak, 16-bit converters, velocities from motor encoders): the
//! joint monitor's settings, friction identified from the measured excitation (or the whole
//! drive model, from its joint torques), the base and joint monitors fed side by side, and what the base compensation is left with when it takes
//! the accelerations the drive torques give.

use crate::data::{Dataset, Row};
use crate::measurement::{DriveMeasurement, Measurement, TORQUE_NOISE};
use crate::replay::{feed, tared, SAMPLE_PERIOD};
use crate::settings::exact_model_config;
use crate::stats::RootMeanSquare;
use crate::{Robot, N};
use dh_dynamics::{
    identify_friction, CollisionMonitor, ContactImpulse, DriveSample, ImpulseHistory,
    JointFriction, JointMonitor, JointMonitorConfig, Payload, RobotDynamics,
};
use dh_identification::log::{read_log, DerivativeFilter};
use dh_identification::{identify_torque_log, TorqueLogIdentification, TorqueOptions};
use std::fmt::Write as _;

/// The joint monitor's settings for these drives: thresholds of 7 times the residual's noise
/// (the torque noise through the observer's first-order filter, a = K dt / (1 + K dt):
/// sigma sqrt(a / (2 - a))) plus 0.1 % of the drive torque for the friction's and the model's
/// errors; a joint responds to a contact when its residual reaches its threshold.
pub fn joint_config(peak: &[f64; N]) -> JointMonitorConfig<N> {
    let gain = 50.0;
    let a = gain * 1e-3 / (1.0 + gain * 1e-3);
    JointMonitorConfig {
        gain,
        threshold: peak.map(|p| 7.0 * TORQUE_NOISE * p * (a / (2.0 - a)).sqrt()),
        torque_fraction: 0.001,
        debounce_samples: 2,
        isolation_ratio: 1.0,
        ..JointMonitorConfig::default()
    }
}

/// A row as the drives measure it.
struct DriveReading {
    t: f64,
    q: [f64; N],
    qd: [f64; N],
    tau: [f64; N],
}

/// The dataset's contact-free excitation as the drives measure it (`seed`: their noise).
fn measured_excitation(
    data: &Dataset,
    peak: &[f64; N],
    seed: u64,
) -> Result<Vec<DriveReading>, String> {
    let rows = data
        .identification
        .as_ref()
        .ok_or("the dataset has no identification run")?;
    let mut drives = DriveMeasurement::new(seed, peak);
    rows.iter()
        .map(|r| {
            let d = r.drive.as_ref().ok_or("a row without drive columns")?;
            Ok(DriveReading {
                t: r.t,
                q: Measurement::encoder(&r.q),
                qd: drives.velocity(&r.q, &d.qd, SAMPLE_PERIOD),
                tau: drives.torque(&d.tau),
            })
        })
        .collect()
}

/// Friction identified from the dataset's contact-free excitation as the drives measure it.
pub fn identify(data: &Dataset, peak: &[f64; N], seed: u64) -> Result<JointFriction<N>, String> {
    let measured = measured_excitation(data, peak, seed)?;
    identify_friction(
        &Robot,
        &Payload::NONE,
        measured.iter().map(|m| DriveSample {
            t: m.t,
            q: &m.q,
            qd: &m.qd,
            tau: &m.tau,
        }),
        0.01,
        100,
        0.002,
    )
    .map_err(|e| e.to_string())
}

/// The robot file identified from the same measured excitation as [`identify`]'s, from its
/// joint torques: links, armature and friction (viscous, Coulomb with its smoothing, offset),
/// as `dh identify --from torques` does it (the rows as CSV text, `t, q, qd, tau`, through
/// `read_log` and `identify_torque_log` with `options`, nothing held out), from `file`; and
/// the reader's notes on the log.
pub fn identify_drive_model(
    data: &Dataset,
    file: &dh_dynamics::Robot,
    peak: &[f64; N],
    seed: u64,
    options: &TorqueOptions,
) -> Result<(TorqueLogIdentification, Vec<String>), String> {
    let measured = measured_excitation(data, peak, seed)?;
    let mut text = String::from("t");
    for prefix in ["q", "qd", "tau"] {
        for i in 1..=N {
            let _ = write!(text, ",{prefix}{i}");
        }
    }
    text.push('\n');
    // Each torque is held from its sample over the next step, so it explains the motion over
    // that step: written with the state at the step's middle (halfway between the samples).
    for pair in measured.windows(2) {
        let (now, next) = (&pair[0], &pair[1]);
        let _ = write!(text, "{}", 0.5 * (now.t + next.t));
        let middle = |a: &[f64; N], b: &[f64; N]| -> [f64; N] {
            std::array::from_fn(|i| 0.5 * (a[i] + b[i]))
        };
        let (q, qd) = (middle(&now.q, &next.q), middle(&now.qd, &next.qd));
        for v in q.iter().chain(&qd).chain(&now.tau) {
            let _ = write!(text, ",{v}");
        }
        text.push('\n');
    }
    let log = read_log("identification.csv", &text, N, &DerivativeFilter::default())
        .map_err(|e| e.to_string())?;
    let fit = identify_torque_log(file, &log, 0.0, options)?;
    Ok((fit, log.notes()))
}

/// What one sample gave both monitors.
pub struct FusedSample {
    /// Whether the base monitor raised a contact.
    pub base: bool,
    /// Whether the joint monitor raised one.
    pub joint: bool,
    /// Each joint's |residual| / threshold.
    pub ratios: [f64; N],
}

/// A contact's impulses on the base and on the joints.
#[derive(Clone, Copy)]
pub struct Impulses {
    pub base: ContactImpulse<N>,
    /// Over the base impulse's samples; `None` where the history does not cover them.
    pub joints: Option<[f64; N]>,
}

/// What fused detection needs of its base side: a monitor of the base sensor, fed one row at a
/// time with the motor encoders' position and velocity of that row beside (the base momentum
/// monitor takes its state from them).
pub trait BaseSide {
    /// One sample at the row's time `t`; whether it raised a contact.
    fn sample(&mut self, t: f64, row: &Row, q: &[f64; N], qd: &[f64; N]) -> bool;
    fn in_contact(&self) -> bool;
    fn contact_impulse(&self) -> Option<ContactImpulse<N>>;
    /// How much later than its row's instant a sample reaches the monitor, s (a detection
    /// counts from then).
    fn latency(&self) -> f64 {
        0.0
    }
    /// The recorded cycles are not continuous with each other.
    fn new_recording(&mut self) {}
}

/// The collision monitor as every base-sensor study feeds it: the controller's commanded
/// velocity and feed-forward acceleration, the sensor's readings under [`Measurement`].
pub struct CommandedBase {
    pub monitor: CollisionMonitor<Robot, N>,
    sensor: Measurement,
}

impl CommandedBase {
    /// The exact model's monitor ([`exact_model_config`]), tared on `rest`.
    pub fn new(seed: u64, rest: &[Row]) -> Self {
        let mut sensor = Measurement::new(seed);
        let monitor = tared(Robot, exact_model_config(), rest, &mut sensor);
        CommandedBase { monitor, sensor }
    }
}

impl BaseSide for CommandedBase {
    fn sample(&mut self, t: f64, row: &Row, _: &[f64; N], _: &[f64; N]) -> bool {
        feed(&mut self.monitor, &mut self.sensor, row, t).is_some_and(|s| s.event.is_some())
    }
    fn in_contact(&self) -> bool {
        self.monitor.in_contact()
    }
    fn contact_impulse(&self) -> Option<ContactImpulse<N>> {
        self.monitor.contact_impulse()
    }
}

/// Both monitors of one run: the base side `B` and the joint monitor, whose model `J` is the
/// compiled robot with friction identified apart, or a robot file identified with its drives.
pub struct Monitors<J = Robot, B = CommandedBase> {
    pub base: B,
    pub joint: JointMonitor<J, N>,
    drives: DriveMeasurement,
    /// Each joint's peak drive torque (its noise is a fraction of it).
    pub peak: [f64; N],
    /// The joint observer's running impulse over the last half second.
    history: Box<ImpulseHistory<N, 512>>,
}

impl<J: RobotDynamics<N>> Monitors<J> {
    /// The collision monitor tared on `rest` ([`CommandedBase`]), and `joint`.
    pub fn new(seed: u64, peak: &[f64; N], joint: JointMonitor<J, N>, rest: &[Row]) -> Self {
        Monitors::with_base(CommandedBase::new(seed, rest), seed, peak, joint)
    }
}

impl<J: RobotDynamics<N>, B: BaseSide> Monitors<J, B> {
    /// `base` and `joint`, the drives' noise drawn from `seed`.
    pub fn with_base(base: B, seed: u64, peak: &[f64; N], joint: JointMonitor<J, N>) -> Self {
        Monitors {
            base,
            joint,
            drives: DriveMeasurement::new(seed ^ 0x5eed, peak),
            peak: *peak,
            history: Box::default(),
        }
    }

    /// The recorded cycles are not continuous with each other: the observers and the
    /// velocity estimate start again at each (the collision monitor carries on).
    pub fn new_recording(&mut self) {
        self.joint.reset();
        self.drives.restart();
        self.base.new_recording();
    }

    /// The base monitor's contact impulse and the joints' impulse over the same samples.
    pub fn impulses(&self) -> Option<Impulses> {
        let base = self.base.contact_impulse()?;
        Some(Impulses {
            joints: self.history.between(base.integrated_from, base.end),
            base,
        })
    }

    /// One sample at time `t`: the base side with the row, the joint monitor with the drives'
    /// readings.
    pub fn update(&mut self, t: f64, row: &Row) -> FusedSample {
        let d = row.drive.expect("the drives dataset");
        let q = Measurement::encoder(&row.q);
        let qd = self.drives.velocity(&row.q, &d.qd, SAMPLE_PERIOD);
        let tau = self.drives.torque(&d.tau);
        let base = self
            .base
            .sample(t, row, &DriveMeasurement::position(&row.q), &qd);
        let (joint, ratios) = match self.joint.update(t, &q, &qd, &tau) {
            Ok(s) => {
                self.history.push(t, &s);
                (
                    s.event.is_some(),
                    std::array::from_fn(|i| s.residual[i].abs() / s.threshold[i]),
                )
            }
            Err(_) => (false, [0.0; N]),
        };
        FusedSample {
            base,
            joint,
            ratios,
        }
    }
}

/// The base compensation's residual RMS per axis two ways ([`applied_acceleration_residuals`]).
#[derive(Clone, Copy, Debug)]
pub struct BaseResiduals {
    /// With the accelerations the controller hands the monitor.
    pub commanded: [f64; 6],
    /// With the accelerations the measured drive torques give.
    pub applied: [f64; 6],
}

/// What the base compensation is left with on the contact-free cycles (clean sensor, RMS per
/// axis) with the accelerations the controller hands it (`qdd_ff`, at `qd_cmd`), and with the
/// accelerations the measured drive torques give at the drives' velocities,
/// `forward_dynamics(q, qd, tau - friction(qd) + r)` (r: the joint residual, the contact's
/// torque), which would show the base a contact's whole wrench once the observer has
/// converged, instead of after the servo's response.
pub fn applied_acceleration_residuals(
    data: &Dataset,
    peak: &[f64; N],
    friction: JointFriction<N>,
    seed: u64,
) -> BaseResiduals {
    let mut joint = JointMonitor::new(Robot, joint_config(peak), friction).expect("valid settings");
    let mut drives = DriveMeasurement::new(seed, peak);
    let (mut commanded, mut applied) = (RootMeanSquare::default(), RootMeanSquare::default());
    for cycle in &data.free {
        joint.reset();
        drives.restart();
        for row in cycle {
            let d = row.drive.expect("the drives dataset");
            let q = Measurement::encoder(&row.q);
            let qd = drives.velocity(&row.q, &d.qd, SAMPLE_PERIOD);
            let tau = drives.torque(&d.tau);
            let Ok(status) = joint.update(row.t, &q, &qd, &tau) else {
                continue;
            };
            let f = friction.torque(&qd);
            let net: [f64; N] = std::array::from_fn(|i| tau[i] - f[i] + status.residual[i]);
            let qdd = Robot::forward_dynamics(&q, &qd, &net);
            let with_applied = row.wrench - Robot::base_wrench(&q, &qd, &qdd);
            let with_commanded = row.wrench - Robot::base_wrench(&q, &row.qd, &row.qdd);
            applied.add(&with_applied.to_array(), 1.0);
            commanded.add(&with_commanded.to_array(), 1.0);
        }
    }
    BaseResiduals {
        commanded: commanded.value(),
        applied: applied.value(),
    }
}
