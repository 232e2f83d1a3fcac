//! Detection that fuses the base sensor with the drives' torques (issue 12): the simulated
//! contacts of `validation/collision/drives/` (the same trajectories and contacts as the
//! base-only evaluation, joint friction in the simulated robot, the drive torques logged),
//! under the base sensor's measurement model and a drive model:
//!
//! [`DriveMeasurement`] (torque noise of 0.5 % of each joint's peak, 16-bit converters,
//! velocities from motor encoders).
//!
//! Friction is identified first from the dataset's contact-free excitation, as measured. The
//! base monitor ([`crate::evaluation::exact_model_config`]) and the [`JointMonitor`] then run
//! side by side on every sample: a contact is detected when either raises it; the joint
//! residual isolates the touched link to the last responding joint or beyond, and the single
//! force on those links' capsules that explains both the base impulse and the joints' impulse
//! over the same interval ([`fit_contact_with_joints`]) gives the link and the point.

use crate::data::{Dataset, Row, Trial};
use crate::evaluation::{
    exact_model_config, monitor, percentile, reachable, trial_seed, true_contact,
};
use crate::measurement::{DriveMeasurement, Measurement, GEAR_RATIO, TORQUE_NOISE};
use crate::{Robot, N};
use dh_dynamics::{
    fit_contact_on, fit_contact_with_joints, identify_friction, CollisionMonitor, ContactFit,
    ContactImpulse, DriveSample, ImpulseHistory, JointFriction, JointImpulse, JointMonitor,
    JointMonitorConfig, Payload,
};

/// How often the case study replays each trial with fresh noise here.
pub const FUSED_REPEATS: usize = 2;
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

/// Friction identified from the dataset's contact-free excitation as the drives measure it.
pub fn identify(data: &Dataset, peak: &[f64; N], seed: u64) -> Result<JointFriction<N>, String> {
    let rows = data
        .identification
        .as_ref()
        .ok_or("the dataset has no identification run")?;
    let mut drives = DriveMeasurement::new(seed, peak);
    // (t, q, qd, tau) as measured.
    type Measured = (f64, [f64; N], [f64; N], [f64; N]);
    let measured: Vec<Measured> = rows
        .iter()
        .map(|r| {
            let d = r.drive.as_ref().ok_or("a row without drive columns")?;
            let q = Measurement::encoder(&r.q);
            Ok((
                r.t,
                q,
                drives.velocity(&r.q, &d.qd, 1e-3),
                drives.torque(&d.tau),
            ))
        })
        .collect::<Result<_, String>>()?;
    identify_friction(
        &Robot,
        &Payload::NONE,
        measured
            .iter()
            .map(|(t, q, qd, tau)| DriveSample { t: *t, q, qd, tau }),
        0.01,
        100,
        0.002,
    )
    .map_err(|e| e.to_string())
}

/// How long after the detection the joint residuals are watched for isolating the link, s.
pub const ISOLATION_WINDOW: f64 = 0.1;

/// What the fused evaluation measured.
#[derive(Default)]
pub struct FusedResults {
    /// (detected, trials) of the 100 N contacts, fused and by the joint residual alone.
    pub detected_100n: (usize, usize),
    pub detected_100n_joint_only: usize,
    /// Delays of the detected 100 N contacts, ms: fused (ramps and impacts together).
    pub delays_100n: Vec<f64>,
    pub false_positives: usize,
    pub collision_free_seconds: f64,
    /// Every localised contact: the fit of both impulses and that of the base impulse alone.
    pub localised: Vec<Localised>,
    /// Contacts left out of the localisation: not reachable at the impulse's pose, and (none
    /// expected) without the joints' impulse over the base impulse's samples.
    pub unreachable: usize,
    pub without_joint_impulse: usize,
    pub trial_false_alarms: usize,
}

/// One contact's localisation.
#[derive(Clone, Copy)]
pub struct Localised {
    pub peak_n: f64,
    pub impact: bool,
    /// The fit of the base and joint impulses together.
    pub both: Outcome,
    /// The fit of the base impulse alone on the same candidates.
    pub base_only: Outcome,
}

/// How near one fit came.
#[derive(Clone, Copy)]
pub struct Outcome {
    pub error_mm: f64,
    pub right_link: bool,
}

impl Outcome {
    fn of(fit: &ContactFit, truth: &nalgebra::Vector3<f64>, trial: &Trial) -> Self {
        Outcome {
            error_mm: (fit.point - truth).norm() * 1e3,
            right_link: fit.link + 1 == trial.link,
        }
    }
}

impl Localised {
    /// The fit of both impulses, or (`base_only`) of the base impulse alone.
    pub fn outcome(&self, base_only: bool) -> &Outcome {
        if base_only {
            &self.base_only
        } else {
            &self.both
        }
    }
}

impl FusedResults {
    pub fn detection_rate_100n(&self) -> f64 {
        self.detected_100n.0 as f64 / self.detected_100n.1.max(1) as f64
    }
    pub fn delay_ms_p95(&self) -> Option<f64> {
        percentile(&mut self.delays_100n.clone(), 95.0)
    }
    /// The median error of the contacts that `keep` selects, of the fit both impulses give or
    /// (`base_only`) of the base impulse's.
    pub fn localisation_error_mm_median(
        &self,
        keep: impl Fn(&Localised) -> bool,
        base_only: bool,
    ) -> Option<f64> {
        let mut errors: Vec<f64> = (self.localised.iter().filter(|l| keep(l)))
            .map(|l| l.outcome(base_only).error_mm)
            .collect();
        percentile(&mut errors, 50.0)
    }
    /// The fraction of the contacts that `keep` selects localised on the right link.
    pub fn right_link_fraction(&self, keep: impl Fn(&Localised) -> bool, base_only: bool) -> f64 {
        let kept = || self.localised.iter().filter(|l| keep(l));
        let right = kept().filter(|l| l.outcome(base_only).right_link).count();
        right as f64 / kept().count().max(1) as f64
    }
    /// On how many contacts the joints' impulse brought the fit nearer, and on how many
    /// farther, than the base impulse's alone.
    pub fn nearer_and_farther_with_joints(&self) -> (usize, usize) {
        let count = |nearer: bool| {
            (self.localised.iter())
                .filter(|l| l.both.error_mm != l.base_only.error_mm)
                .filter(|l| (l.both.error_mm < l.base_only.error_mm) == nearer)
                .count()
        };
        (count(true), count(false))
    }
}

/// Both monitors of one run, tared on the first cycle's rest.
struct Monitors {
    base: CollisionMonitor<Robot, N>,
    joint: JointMonitor<Robot, N>,
    sensor: Measurement,
    drives: DriveMeasurement,
    /// Each joint's peak drive torque (its noise is a fraction of it).
    peak: [f64; N],
    /// The joint observer's running impulse over the last half second.
    history: Box<ImpulseHistory<N, 512>>,
}

impl Monitors {
    fn new(seed: u64, peak: &[f64; N], friction: JointFriction<N>, rest: &[Row]) -> Self {
        let mut sensor = Measurement::new(seed);
        let base = monitor(Robot, exact_model_config(), rest, &mut sensor);
        Monitors {
            base,
            joint: JointMonitor::new(Robot, joint_config(peak), friction).expect("valid settings"),
            sensor,
            drives: DriveMeasurement::new(seed ^ 0x5eed, peak),
            peak: *peak,
            history: Box::default(),
        }
    }

    /// The recorded cycles are not continuous with each other: the observer and the velocity
    /// estimate start again at each (the base monitor carries on).
    fn new_recording(&mut self) {
        self.joint.reset();
        self.drives.restart();
    }

    /// The base monitor's contact impulse and the joints' impulse over the same samples.
    fn impulses(&self) -> Option<(ContactImpulse<N>, Option<[f64; N]>)> {
        let c = self.base.contact_impulse()?;
        Some((c, self.history.between(c.integrated_from, c.end)))
    }

    /// One sample at time t: whether either monitor raised a contact, and each joint's
    /// |residual| / threshold.
    fn update(&mut self, t: f64, row: &Row) -> (bool, bool, [f64; N]) {
        let d = row.drive.expect("the drives dataset");
        let raw = self.sensor.sensor(&row.wrench, t);
        let q = Measurement::encoder(&row.q);
        let qd = self.drives.velocity(&row.q, &d.qd, 1e-3);
        let tau = self.drives.torque(&d.tau);
        let base = self
            .base
            .update(t, &raw, &q, &row.qd, &row.qdd)
            .is_ok_and(|s| s.event.is_some());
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
        (base, joint, ratios)
    }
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
) -> ([f64; 6], [f64; 6]) {
    let mut joint = JointMonitor::new(Robot, joint_config(peak), friction).expect("valid settings");
    let mut drives = DriveMeasurement::new(seed, peak);
    let (mut commanded, mut applied, mut count) = ([0.0; 6], [0.0; 6], 0.0f64);
    for cycle in &data.free {
        joint.reset();
        drives.restart();
        for row in cycle {
            let d = row.drive.expect("the drives dataset");
            let q = Measurement::encoder(&row.q);
            let qd = drives.velocity(&row.q, &d.qd, 1e-3);
            let tau = drives.torque(&d.tau);
            let Ok(status) = joint.update(row.t, &q, &qd, &tau) else {
                continue;
            };
            let f = friction.torque(&qd);
            let net: [f64; N] = std::array::from_fn(|i| tau[i] - f[i] + status.residual[i]);
            let qdd = Robot::forward_dynamics(&q, &qd, &net);
            let with_applied = row.wrench - Robot::base_wrench(&q, &qd, &qdd);
            let with_commanded = row.wrench - Robot::base_wrench(&q, &row.qd, &row.qdd);
            for k in 0..6 {
                applied[k] += with_applied.to_array()[k].powi(2);
                commanded[k] += with_commanded.to_array()[k].powi(2);
            }
            count += 1.0;
        }
    }
    let rms = |s: [f64; 6]| s.map(|v| (v / count.max(1.0)).sqrt());
    (rms(commanded), rms(applied))
}

/// Every trial `repeats` times with fresh noise, and the contact-free cycles for
/// `free_seconds`.
pub fn evaluate_fused(
    data: &Dataset,
    robot: &dh_dynamics::Robot,
    peak: &[f64; N],
    friction: JointFriction<N>,
    seed: u64,
    repeats: usize,
    free_seconds: f64,
) -> FusedResults {
    let rest = &data.free[0][..200.min(data.free[0].len())];
    let mut r = FusedResults::default();
    for (k, trial) in data.trials.iter().enumerate() {
        for repeat in 0..repeats {
            let mut m = Monitors::new(trial_seed(seed, k, repeats, repeat), peak, friction, rest);
            run_trial(&mut m, trial, robot, &mut r);
        }
    }
    let mut m = Monitors::new(seed ^ 0xf00d, peak, friction, rest);
    let mut t = 0.0;
    'hour: loop {
        for cycle in &data.free {
            m.new_recording();
            for row in cycle {
                t += 1e-3;
                let (base, joint, _) = m.update(t, row);
                r.false_positives += usize::from(base || joint);
            }
            if t >= free_seconds {
                break 'hour;
            }
        }
    }
    r.collision_free_seconds = t;
    r
}

fn run_trial(m: &mut Monitors, trial: &Trial, robot: &dh_dynamics::Robot, r: &mut FusedResults) {
    let (mut fused, mut joint_only) = (None, None);
    // The base impulse once the contact has cleared, and the joints' over its interval.
    let mut impulse = None;
    // Per joint, the largest |residual| / threshold within ISOLATION_WINDOW of the detection.
    let mut peak = [0.0f64; N];
    for row in &trial.rows {
        let (base, joint, ratios) = m.update(row.t, row);
        if fused.is_some_and(|d: f64| row.t - trial.onset <= d + ISOLATION_WINDOW) {
            for (p, r) in peak.iter_mut().zip(ratios) {
                *p = p.max(r);
            }
        }
        if (base || joint) && row.t + 1e-9 < trial.onset {
            r.trial_false_alarms += 1;
        } else if base || joint {
            fused.get_or_insert(row.t - trial.onset);
            if joint {
                joint_only.get_or_insert(row.t - trial.onset);
            }
        }
        if fused.is_some() && impulse.is_none() && !m.base.in_contact() {
            impulse = m.impulses();
        }
    }
    if trial.peak_n == 100.0 {
        r.detected_100n.1 += 1;
        r.detected_100n.0 += usize::from(fused.is_some());
        r.detected_100n_joint_only += usize::from(joint_only.is_some());
        if let Some(delay) = fused {
            r.delays_100n.push(delay * 1e3);
        }
    }
    if fused.is_none() {
        return;
    }
    // The last joint whose residual responded: a contact on link i moves joints 1..i only, so
    // the touched link is that one or a later one (a force through or along a joint's axis
    // gives it no torque); the base impulse's fit chooses among them.
    let isolation = m.joint.config().isolation_ratio;
    let responding = peak.iter().rposition(|&p| p >= isolation).unwrap_or(0);
    let Some((contact, joint_impulse)) = impulse.or_else(|| m.impulses()) else {
        return;
    };
    let candidates: [bool; N] = std::array::from_fn(|i| i >= responding);
    let (truth, push) = true_contact(robot, &contact.pose, trial);
    // As in the base-only evaluation: a contact that no pusher could reach at the impulse's
    // pose (the robot has moved into its path) is left out.
    if !reachable(&contact.pose, trial.link, &truth, &push) {
        r.unreachable += 1;
        return;
    }
    let Some(impulse) = joint_impulse else {
        r.without_joint_impulse += 1;
        return;
    };
    let capsules = Robot::capsules(&contact.pose);
    let base_only = fit_contact_on(&contact.impulse, &capsules, &candidates, 0.0);
    // Each joint weighs as the sensor's noise over its torque's (per sample, so per impulse).
    let joints = JointImpulse {
        axes: Robot::joint_axes(&contact.pose),
        impulse,
        weight: m.peak.map(|p| Measurement::SIGMA[0] / (TORQUE_NOISE * p)),
    };
    let both = fit_contact_with_joints(&contact.impulse, &joints, &capsules, &candidates, 0.0);
    if let (Some(fit), Some(alone)) = (both, base_only) {
        r.localised.push(Localised {
            peak_n: trial.peak_n,
            impact: trial.impact,
            both: Outcome::of(&fit, &truth, trial),
            base_only: Outcome::of(&alone, &truth, trial),
        });
    }
}

/// The whole fused evaluation: friction identified, then the trials and the contact-free run.
pub struct FusedStudy {
    pub peak: [f64; N],
    /// The simulated robot's friction (index.json) and the identified one.
    pub true_friction: JointFriction<N>,
    pub friction: JointFriction<N>,
    pub results: FusedResults,
    pub repeats: usize,
    /// [`applied_acceleration_residuals`]: commanded, applied.
    pub residual_commanded: [f64; 6],
    pub residual_applied: [f64; 6],
}

fn numbers<const K: usize>(value: &serde_json::Value, what: &str) -> Result<[f64; K], String> {
    let list: Vec<f64> = value
        .as_array()
        .ok_or(format!("drives/index.json: no {what}"))?
        .iter()
        .filter_map(serde_json::Value::as_f64)
        .collect();
    list.try_into()
        .map_err(|_| format!("drives/index.json: {what} is not {K} numbers"))
}

impl FusedStudy {
    /// Friction identified, then every trial `repeats` times and `free_seconds` contact-free.
    pub fn run(
        robot: &dh_dynamics::Robot,
        repeats: usize,
        free_seconds: f64,
    ) -> Result<Self, String> {
        let dir = crate::data::COLLISION_DRIVES;
        let index: serde_json::Value = serde_json::from_slice(
            &std::fs::read(format!("{dir}/index.json")).map_err(|e| format!("{dir}: {e}"))?,
        )
        .map_err(|e| format!("{dir}/index.json: {e}"))?;
        let peak = numbers(&index["peak_drive_torque_nm"], "peak_drive_torque_nm")?;
        let f = &index["friction"];
        let true_friction = JointFriction::new(
            numbers(&f["viscous_nm_s_per_rad"], "friction.viscous_nm_s_per_rad")?,
            numbers(&f["coulomb_nm"], "friction.coulomb_nm")?,
            f["smooth_rad_s"]
                .as_f64()
                .ok_or("drives/index.json: no smooth_rad_s")?,
        )
        .map_err(|e| e.to_string())?;
        let data = crate::data::load_collision(dir)?;
        let friction = identify(&data, &peak, 2041)?;
        let results = evaluate_fused(&data, robot, &peak, friction, 2042, repeats, free_seconds);
        let (residual_commanded, residual_applied) =
            applied_acceleration_residuals(&data, &peak, friction, 2043);
        Ok(FusedStudy {
            peak,
            true_friction,
            friction,
            results,
            repeats,
            residual_commanded,
            residual_applied,
        })
    }

    /// The largest relative error of the identified friction, viscous and Coulomb.
    pub fn friction_error(&self) -> (f64, f64) {
        let worst = |a: &[f64; N], b: &[f64; N]| {
            (0..N)
                .map(|i| (a[i] - b[i]).abs() / b[i].abs())
                .fold(0.0, f64::max)
        };
        (
            worst(&self.friction.viscous, &self.true_friction.viscous),
            worst(&self.friction.coulomb, &self.true_friction.coulomb),
        )
    }

    pub fn print(&self) {
        let r = &self.results;
        println!(
            "\nFused detection (base sensor + drive torques), {} noise draws per trial",
            self.repeats
        );
        let (v, c) = self.friction_error();
        println!(
            "  friction identified: viscous {:?} N*m*s/rad, Coulomb {:?} N*m (worst errors {:.1} %, {:.1} %)",
            self.friction.viscous.map(|x| (x * 1000.0).round() / 1000.0),
            self.friction.coulomb.map(|x| (x * 1000.0).round() / 1000.0),
            100.0 * v,
            100.0 * c
        );
        println!(
            "  100 N detected {:.1} % (joint residual alone {:.1} %), delay p95 {:.1} ms",
            100.0 * r.detection_rate_100n(),
            100.0 * r.detected_100n_joint_only as f64 / r.detected_100n.1.max(1) as f64,
            r.delay_ms_p95().unwrap_or(f64::NAN)
        );
        println!(
            "  false positives {} in {:.0} s, before onset in trials {}",
            r.false_positives, r.collision_free_seconds, r.trial_false_alarms
        );
        let show = |v: &[f64; 6]| v.map(|x| format!("{x:.1}")).join(" ");
        println!(
            "  base residual RMS contact-free (clean sensor), commanded qdd: {}\n    with the applied torques' qdd: {}",
            show(&self.residual_commanded),
            show(&self.residual_applied)
        );
        for (what, base_only) in [("both impulses", false), ("base impulse alone", true)] {
            let median = |keep: &dyn Fn(&Localised) -> bool| {
                r.localisation_error_mm_median(keep, base_only)
                    .unwrap_or(f64::NAN)
            };
            println!(
                "  fit of the {what}: right link {:.1} % of {} (100 N: {:.1} %), localisation median {:.1} mm (100 N: {:.1} mm; ramps {:.1}, impacts {:.1})",
                100.0 * r.right_link_fraction(|_| true, base_only),
                r.localised.len(),
                100.0 * r.right_link_fraction(|l| l.peak_n == 100.0, base_only),
                median(&|_| true),
                median(&|l| l.peak_n == 100.0),
                median(&|l| l.peak_n == 100.0 && !l.impact),
                median(&|l| l.peak_n == 100.0 && l.impact),
            );
        }
        let (nearer, farther) = r.nearer_and_farther_with_joints();
        println!(
            "  the joints' impulse brought the fit nearer on {nearer} contacts, farther on {farther}; {} unreachable left out",
            r.unreachable
        );
    }
}

impl FusedStudy {
    /// `summary.json`'s `collision_fused`: the keys of `collision`'s figures plus `right_link`
    /// (`localisation_error_mm_median` over every force, as there; the goal's 100 N figure
    /// beside it), and the same contacts' fit of the base impulse alone.
    pub fn summary(&self) -> serde_json::Value {
        let r = &self.results;
        let (v, c) = self.friction_error();
        let (nearer, farther) = r.nearer_and_farther_with_joints();
        serde_json::json!({
            "detection_rate_100n": r.detection_rate_100n(),
            "detection_rate_100n_joint_residual_alone":
                r.detected_100n_joint_only as f64 / r.detected_100n.1.max(1) as f64,
            "delay_ms_p95": r.delay_ms_p95(),
            "false_positives": r.false_positives,
            "collision_free_seconds": r.collision_free_seconds,
            "false_alarms_before_onset_in_trials": r.trial_false_alarms,
            "localisation_error_mm_median": r.localisation_error_mm_median(|_| true, false),
            "localisation_error_mm_median_100n":
                r.localisation_error_mm_median(|l| l.peak_n == 100.0, false),
            "localisation_error_mm_median_100n_ramps":
                r.localisation_error_mm_median(|l| l.peak_n == 100.0 && !l.impact, false),
            "localisation_error_mm_median_100n_impacts":
                r.localisation_error_mm_median(|l| l.peak_n == 100.0 && l.impact, false),
            "right_link": r.right_link_fraction(|_| true, false),
            "right_link_100n": r.right_link_fraction(|l| l.peak_n == 100.0, false),
            "joint_impulse_brought_the_fit_nearer_and_farther": [nearer, farther],
            "localised_contacts": r.localised.len(),
            "unreachable_contacts_left_out": r.unreachable,
            "contacts_without_joint_impulse": r.without_joint_impulse,
            "localised_by": "the single force on the capsules that explains the base impulse and the joints' impulse together",
            "base_impulse_alone": {
                "localisation_error_mm_median": r.localisation_error_mm_median(|_| true, true),
                "localisation_error_mm_median_100n":
                    r.localisation_error_mm_median(|l| l.peak_n == 100.0, true),
                "right_link": r.right_link_fraction(|_| true, true),
                "right_link_100n": r.right_link_fraction(|l| l.peak_n == 100.0, true),
            },
            "base_residual_rms_contact_free": {
                "commanded_acceleration": self.residual_commanded.to_vec(),
                "applied_torque_acceleration": self.residual_applied.to_vec(),
            },
            "noise_repeats": self.repeats,
            "friction_identified": {
                "viscous_nm_s_per_rad": self.friction.viscous.to_vec(),
                "coulomb_nm": self.friction.coulomb.to_vec(),
                "worst_error_viscous": v,
                "worst_error_coulomb": c,
            },
            "drives": {
                "torque_noise_of_peak": TORQUE_NOISE,
                "peak_torque_nm": self.peak.to_vec(),
                "gear_ratio": GEAR_RATIO,
            },
        })
    }
}
