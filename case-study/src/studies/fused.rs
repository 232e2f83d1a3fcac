//! Detection that fuses the base sensor with the drives' torques: the simulated contacts of
//! `validation/collision/drives/` (the same trajectories and contacts as the base-only
//! studies, joint friction in the simulated robot, the drive torques logged), under the base
//! sensor's measurement model and the drives' ([`crate::drives`]).
//!
//! Friction is identified first from the dataset's contact-free excitation, as measured. The
//! base monitor ([`crate::settings::exact_model_config`]) and the [`JointMonitor`] then run
//! side by side on every sample: a contact is detected when either raises it; the joint
//! residual isolates the touched link to the last responding joint or beyond, and the single
//! force on those links' capsules that explains both the base impulse and the joints' impulse
//! over the same interval ([`fit_contact_with_joints`]) gives the link and the point.
//!
//! [`JointMonitor`]: dh_dynamics::JointMonitor

use crate::contact::TrueContact;
use crate::data::{Dataset, Sensor, Trial};
use crate::drives::{
    self, applied_acceleration_residuals, joint_config, BaseResiduals, BaseSide, Monitors,
};
use crate::measurement::{Measurement, GEAR_RATIO, TORQUE_NOISE};
use crate::replay::{back_to_back, trial_seed};
use crate::stats::{fraction, median, p95, Detections};
use crate::{Robot, N};
use dh_dynamics::model::Drive;
use dh_dynamics::{
    fit_contact_on, fit_contact_with_joints, ContactFit, JointFriction, JointImpulse, JointMonitor,
    RobotDynamics, RuntimeRobot,
};
use dh_identification::{TorqueLogIdentification, TorqueOptions};

/// How often the case study replays each trial with fresh noise here.
pub const FUSED_REPEATS: usize = 2;

/// How long after the detection the joint residuals are watched for isolating the link, s.
pub const ISOLATION_WINDOW: f64 = 0.1;

/// What the fused evaluation measured.
#[derive(Default)]
pub struct FusedResults {
    /// The 100 N contacts, fused.
    pub detected_100n: Detections,
    /// Of them, those the joint residual raised.
    pub detected_100n_joint_only: usize,
    /// Delays of the detected 100 N contacts, ms: fused (ramps and impacts together).
    pub delays_100n: Vec<f64>,
    pub false_positives: usize,
    /// Of them, those the joint residual raised.
    pub false_positives_joint: usize,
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
    fn of(fit: &ContactFit, truth: &TrueContact, trial: &Trial) -> Self {
        Outcome {
            error_mm: truth.error_mm(&fit.point),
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
        self.detected_100n.rate()
    }
    /// Of the 100 N contacts, the fraction the joint residual raised.
    pub fn joint_only_rate_100n(&self) -> f64 {
        fraction(self.detected_100n_joint_only, self.detected_100n.trials)
    }
    pub fn delay_ms_p95(&self) -> Option<f64> {
        p95(&self.delays_100n)
    }
    /// The median error of the contacts that `keep` selects, of the fit both impulses give or
    /// (`base_only`) of the base impulse's.
    pub fn localisation_error_mm_median(
        &self,
        keep: impl Fn(&Localised) -> bool,
        base_only: bool,
    ) -> Option<f64> {
        let errors: Vec<f64> = (self.localised.iter().filter(|l| keep(l)))
            .map(|l| l.outcome(base_only).error_mm)
            .collect();
        median(&errors)
    }
    /// The fraction of the contacts that `keep` selects localised on the right link.
    pub fn right_link_fraction(&self, keep: impl Fn(&Localised) -> bool, base_only: bool) -> f64 {
        let kept = || self.localised.iter().filter(|l| keep(l));
        let right = kept().filter(|l| l.outcome(base_only).right_link).count();
        fraction(right, kept().count())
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

/// Every trial `repeats` times with fresh noise, and the contact-free cycles for
/// `free_seconds`, the joint monitor a copy of `joint` each run.
pub fn evaluate_fused<J: RobotDynamics<N> + Clone>(
    data: &Dataset,
    robot: &dh_dynamics::Robot,
    peak: &[f64; N],
    joint: &JointMonitor<J, N>,
    seed: u64,
    repeats: usize,
    free_seconds: f64,
) -> FusedResults {
    let rest = &data.free[0][..200.min(data.free[0].len())];
    let monitors = |seed| Monitors::new(seed, peak, joint.clone(), rest);
    evaluate_fused_with(data, robot, monitors, seed, repeats, free_seconds)
}

/// [`evaluate_fused`] with the monitors that `monitors` makes from a run's seed.
pub fn evaluate_fused_with<J: RobotDynamics<N>, B: BaseSide>(
    data: &Dataset,
    robot: &dh_dynamics::Robot,
    monitors: impl Fn(u64) -> Monitors<J, B>,
    seed: u64,
    repeats: usize,
    free_seconds: f64,
) -> FusedResults {
    let mut r = FusedResults::default();
    for (k, trial) in data.trials.iter().enumerate() {
        for repeat in 0..repeats {
            let mut m = monitors(trial_seed(seed, k, repeats, repeat));
            run_trial(&mut m, trial, robot, &mut r);
        }
    }
    let mut m = monitors(seed ^ 0xf00d);
    r.collision_free_seconds = back_to_back(&data.free, free_seconds, |sample| {
        if sample.starts_cycle {
            m.new_recording();
        }
        let s = m.update(sample.t, sample.row);
        r.false_positives += usize::from(s.base || s.joint);
        r.false_positives_joint += usize::from(s.joint);
    });
    r
}

fn run_trial<J: RobotDynamics<N>, B: BaseSide>(
    m: &mut Monitors<J, B>,
    trial: &Trial,
    robot: &dh_dynamics::Robot,
    r: &mut FusedResults,
) {
    let (mut fused, mut joint_only) = (None, None);
    // The base impulse once the contact has cleared, and the joints' over its interval.
    let mut impulse = None;
    // Per joint, the largest |residual| / threshold within ISOLATION_WINDOW of the detection.
    let mut peak = [0.0f64; N];
    // The base side's samples reach it this much after their row's instant.
    let latency = m.base.latency();
    for row in &trial.rows {
        let s = m.update(row.t, row);
        if fused.is_some_and(|d: f64| row.t - trial.onset <= d + ISOLATION_WINDOW) {
            for (p, r) in peak.iter_mut().zip(s.ratios) {
                *p = p.max(r);
            }
        }
        if (s.base || s.joint) && row.t + 1e-9 < trial.onset {
            r.trial_false_alarms += 1;
        } else if s.base || s.joint {
            let at = match s.joint {
                true => row.t,
                false => row.t + latency,
            };
            let earliest = fused.map_or(at - trial.onset, |d: f64| d.min(at - trial.onset));
            fused = Some(earliest);
            if s.joint {
                joint_only.get_or_insert(row.t - trial.onset);
            }
        }
        if fused.is_some() && impulse.is_none() && !m.base.in_contact() {
            impulse = m.impulses();
        }
    }
    if trial.peak_n == 100.0 {
        r.detected_100n.add(fused.is_some());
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
    let Some(impulses) = impulse.or_else(|| m.impulses()) else {
        return;
    };
    let candidates: [bool; N] = std::array::from_fn(|i| i >= responding);
    let contact = impulses.base;
    let truth = TrueContact::at(robot, &contact.pose, trial);
    // As in the base-only studies: a contact that no pusher could reach at the impulse's pose
    // (the robot has moved into its path) is left out.
    if !truth.reachable(&contact.pose, trial.link) {
        r.unreachable += 1;
        return;
    }
    let Some(impulse) = impulses.joints else {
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
    /// The joint monitor on a robot file identified with its drives from the same measured
    /// excitation ([`drives::identify_drive_model`], `JointMonitor::with_drives`): the same
    /// trials, noise draws and contact-free replay.
    pub identified: IdentifiedDrives,
    pub repeats: usize,
    /// [`applied_acceleration_residuals`].
    pub base_residuals: BaseResiduals,
}

/// The fused evaluation with the joint monitor on the identified drive model.
pub struct IdentifiedDrives {
    pub fit: TorqueLogIdentification,
    /// The log reader's notes on the measured excitation.
    pub notes: Vec<String>,
    pub results: FusedResults,
}

impl IdentifiedDrives {
    pub fn drives(&self) -> Vec<Drive> {
        (self.fit.identified.robot.joints.iter())
            .map(|j| j.drive)
            .collect()
    }
}

pub(crate) fn numbers<const K: usize>(
    value: &serde_json::Value,
    what: &str,
) -> Result<[f64; K], String> {
    let list: Vec<f64> = value
        .as_array()
        .ok_or(format!("drives/index.json: no {what}"))?
        .iter()
        .filter_map(serde_json::Value::as_f64)
        .collect();
    list.try_into()
        .map_err(|_| format!("drives/index.json: {what} is not {K} numbers"))
}

/// The relative errors of the identified friction: the worst joint's, viscous and Coulomb.
#[derive(Clone, Copy, Debug)]
pub struct FrictionError {
    pub viscous: f64,
    pub coulomb: f64,
}

impl FusedStudy {
    /// Friction identified, then every trial `repeats` times and `free_seconds` contact-free,
    /// against `robot` (the robot file's model) as the truth.
    pub fn run(
        robot: &dh_dynamics::Robot,
        repeats: usize,
        free_seconds: f64,
        sensor: Sensor,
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
        let data = crate::data::load_collision(dir, sensor)?;
        let friction = drives::identify(&data, &peak, 2041)?;
        let joint = JointMonitor::new(crate::Robot, joint_config(&peak), friction)
            .map_err(|e| e.to_string())?;
        let results = evaluate_fused(&data, robot, &peak, &joint, 2042, repeats, free_seconds);
        let (fit, notes) =
            drives::identify_drive_model(&data, robot, &peak, 2041, &TorqueOptions::default())?;
        let model =
            RuntimeRobot::<N>::new(fit.identified.robot.clone()).map_err(|e| e.to_string())?;
        let joint =
            JointMonitor::with_drives(model, joint_config(&peak)).map_err(|e| e.to_string())?;
        let identified = IdentifiedDrives {
            results: evaluate_fused(&data, robot, &peak, &joint, 2042, repeats, free_seconds),
            fit,
            notes,
        };
        let base_residuals = applied_acceleration_residuals(&data, &peak, friction, 2043);
        Ok(FusedStudy {
            peak,
            true_friction,
            friction,
            results,
            identified,
            repeats,
            base_residuals,
        })
    }

    /// The largest relative error of the identified friction, viscous and Coulomb.
    pub fn friction_error(&self) -> FrictionError {
        let worst = |a: &[f64; N], b: &[f64; N]| {
            (0..N)
                .map(|i| (a[i] - b[i]).abs() / b[i].abs())
                .fold(0.0, f64::max)
        };
        FrictionError {
            viscous: worst(&self.friction.viscous, &self.true_friction.viscous),
            coulomb: worst(&self.friction.coulomb, &self.true_friction.coulomb),
        }
    }

    pub fn report(&self, out: &mut String) {
        let r = &self.results;
        outln!(
            out,
            "\nFused detection (base sensor + drive torques), {} noise draws per trial",
            self.repeats
        );
        let error = self.friction_error();
        outln!(
            out,
            "  friction identified: viscous {:?} N*m*s/rad, Coulomb {:?} N*m (worst errors {:.1} %, {:.1} %)",
            self.friction.viscous.map(|x| (x * 1000.0).round() / 1000.0),
            self.friction.coulomb.map(|x| (x * 1000.0).round() / 1000.0),
            100.0 * error.viscous,
            100.0 * error.coulomb
        );
        write_detection(out, r);
        let show = |v: &[f64; 6]| v.map(|x| format!("{x:.1}")).join(" ");
        outln!(
            out,
            "  base residual RMS contact-free (clean sensor), commanded qdd: {}\n    with the applied torques' qdd: {}",
            show(&self.base_residuals.commanded),
            show(&self.base_residuals.applied)
        );
        write_localisation(out, r);
        let drives = self.identified.drives();
        let terms = |term: fn(&Drive) -> f64| -> Vec<f64> {
            drives
                .iter()
                .map(|d| (term(d) * 1000.0).round() / 1000.0)
                .collect()
        };
        outln!(
            out,
            "  The joint monitor on the drive model identified from the joint torques (JointMonitor::with_drives):"
        );
        outln!(
            out,
            "    armature {:?} kg*m^2, viscous {:?} N*m*s/rad, Coulomb {:?} N*m over {:?} rad/s, offset {:?} N*m",
            terms(|d| d.armature),
            terms(|d| d.friction.viscous),
            terms(|d| d.friction.coulomb),
            terms(|d| d.friction.smoothing),
            terms(|d| d.friction.offset),
        );
        write_detection(out, &self.identified.results);
        write_localisation(out, &self.identified.results);
    }

    /// `summary.json`'s `collision_fused`: the keys of `collision`'s figures plus `right_link`
    /// (`localisation_error_mm_median` over every force, as there; the goal's 100 N figure
    /// beside it), and the same contacts' fit of the base impulse alone; under
    /// `identified_drive_model` the same figures with the joint monitor on the drive model
    /// identified from the joint torques.
    pub fn summary(&self) -> serde_json::Value {
        let error = self.friction_error();
        let mut fused = detection_summary(&self.results);
        let base_residuals = serde_json::json!({
            "commanded_acceleration": self.base_residuals.commanded.to_vec(),
            "applied_torque_acceleration": self.base_residuals.applied.to_vec(),
        });
        fused.insert("base_residual_rms_contact_free".into(), base_residuals);
        fused.insert("noise_repeats".into(), self.repeats.into());
        let friction = serde_json::json!({
            "viscous_nm_s_per_rad": self.friction.viscous.to_vec(),
            "coulomb_nm": self.friction.coulomb.to_vec(),
            "worst_error_viscous": error.viscous,
            "worst_error_coulomb": error.coulomb,
        });
        fused.insert("friction_identified".into(), friction);
        let drives = serde_json::json!({
            "torque_noise_of_peak": TORQUE_NOISE,
            "peak_torque_nm": self.peak.to_vec(),
            "gear_ratio": GEAR_RATIO,
        });
        fused.insert("drives".into(), drives);
        let fit = &self.identified.fit.identified;
        let mut identified = detection_summary(&self.identified.results);
        let model = serde_json::json!({
            "identified_by": "identify_torque_log on the measured excitation's joint torques (dh identify --from torques), JointMonitor::with_drives",
            "armature": self.identified.drives().iter().map(|d| d.armature).collect::<Vec<_>>(),
            "viscous_nm_s_per_rad": self.identified.drives().iter().map(|d| d.friction.viscous).collect::<Vec<_>>(),
            "coulomb_nm": self.identified.drives().iter().map(|d| d.friction.coulomb).collect::<Vec<_>>(),
            "smoothing_rad_s": self.identified.drives().iter().map(|d| d.friction.smoothing).collect::<Vec<_>>(),
            "offset_nm": self.identified.drives().iter().map(|d| d.friction.offset).collect::<Vec<_>>(),
            "noise_found_nm": fit.noise,
            "training_rms_nm": fit.rms_after,
            "log_notes": self.identified.notes,
        });
        identified.insert("drive_model".into(), model);
        fused.insert("identified_drive_model".into(), identified.into());
        serde_json::json!({ "collision_fused": fused })
    }
}

/// Detection figures of one fused evaluation.
pub(crate) fn write_detection(out: &mut String, r: &FusedResults) {
    outln!(
        out,
        "  100 N detected {:.1} % (joint residual alone {:.1} %), delay p95 {:.1} ms",
        100.0 * r.detection_rate_100n(),
        100.0 * r.joint_only_rate_100n(),
        r.delay_ms_p95().unwrap_or(f64::NAN)
    );
    outln!(
        out,
        "  false positives {} ({} by the joint residual) in {:.0} s, before onset in trials {}",
        r.false_positives,
        r.false_positives_joint,
        r.collision_free_seconds,
        r.trial_false_alarms
    );
}

/// Localisation figures of one fused evaluation.
pub(crate) fn write_localisation(out: &mut String, r: &FusedResults) {
    for (what, base_only) in [("both impulses", false), ("base impulse alone", true)] {
        let median = |keep: &dyn Fn(&Localised) -> bool| {
            r.localisation_error_mm_median(keep, base_only)
                .unwrap_or(f64::NAN)
        };
        outln!(
            out,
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
    outln!(
            out,
        "  the joints' impulse brought the fit nearer on {nearer} contacts, farther on {farther}; {} unreachable left out",
        r.unreachable
    );
}

/// The detection and localisation keys of `collision_fused` for one evaluation.
pub(crate) fn detection_summary(r: &FusedResults) -> serde_json::Map<String, serde_json::Value> {
    let (nearer, farther) = r.nearer_and_farther_with_joints();
    let at_100n = |l: &Localised| l.peak_n == 100.0;
    let value = serde_json::json!({
        "detection_rate_100n": r.detection_rate_100n(),
        "detection_rate_100n_joint_residual_alone": r.joint_only_rate_100n(),
        "delay_ms_p95": r.delay_ms_p95(),
        "false_positives": r.false_positives,
        "false_positives_joint_residual": r.false_positives_joint,
        "collision_free_seconds": r.collision_free_seconds,
        "false_alarms_before_onset_in_trials": r.trial_false_alarms,
        "localisation_error_mm_median": r.localisation_error_mm_median(|_| true, false),
        "localisation_error_mm_median_100n": r.localisation_error_mm_median(at_100n, false),
        "localisation_error_mm_median_100n_ramps":
            r.localisation_error_mm_median(|l| at_100n(l) && !l.impact, false),
        "localisation_error_mm_median_100n_impacts":
            r.localisation_error_mm_median(|l| at_100n(l) && l.impact, false),
        "right_link": r.right_link_fraction(|_| true, false),
        "right_link_100n": r.right_link_fraction(at_100n, false),
        "joint_impulse_brought_the_fit_nearer_and_farther": [nearer, farther],
        "localised_contacts": r.localised.len(),
        "unreachable_contacts_left_out": r.unreachable,
        "contacts_without_joint_impulse": r.without_joint_impulse,
        "localised_by": "the single force on the capsules that explains the base impulse and the joints' impulse together",
        "base_impulse_alone": {
            "localisation_error_mm_median": r.localisation_error_mm_median(|_| true, true),
            "localisation_error_mm_median_100n": r.localisation_error_mm_median(at_100n, true),
            "right_link": r.right_link_fraction(|_| true, true),
            "right_link_100n": r.right_link_fraction(at_100n, true),
        },
    });
    match value {
        serde_json::Value::Object(map) => map,
        _ => serde_json::Map::new(),
    }
}
