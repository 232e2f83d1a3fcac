//! Collision detection from measured signals only: what a real installation has. The drives
//! dataset's contacts (`validation/collision/drives/`: joint friction in the simulated robot,
//! the drive torques logged) read by the real sensor (its mean over each 1 ms period, 1 ms
//! late, with the noise, offset, drift and converter of [`crate::measurement`]), motor
//! encoders and the drives' torques: no commanded velocity or acceleration anywhere.
//!
//! - The model: one robot file, links, sensor offset and drives identified together
//!   (`identify_combined_log`, `dh identify --from both`) from the dataset's excitation as
//!   measured, logged as a controller logs it (each sample's state and torque) with the
//!   sensor's readings interpolated to the samples by an integrator that knows its latency.
//! - The base side: [`BaseMomentumMonitor`](dh_dynamics::BaseMomentumMonitor) with the sensor's period means
//!   ([`SensorSampling::PeriodMean`]), positions from the motor encoders and velocities by
//!   their central difference, which needs the next sample: it arrives with the reading the
//!   latency holds back, so the central difference costs no delay.
//! - The joint side: [`JointMonitor::with_drives`] on the same identified file.
//!
//! The same evaluation with the exact model (the simulated robot's file and friction) shows
//! which thresholds the exact model needs; the identified model runs with the same ones.

use super::fused::{detection_summary, evaluate_fused_with, write_detection, write_localisation};
use super::fused::{numbers, FusedResults};
use crate::data::{load_collision, Dataset, Row, Sensor, COLLISION_DRIVES, SENSOR_LATENCY};
use crate::drives::{BaseSide, Monitors};
use crate::measurement::{DriveMeasurement, Measurement, TORQUE_NOISE};
use crate::replay::SAMPLE_PERIOD;
use crate::stats::RootMeanSquare;
use crate::N;
use dh_dynamics::model::{Drive, Friction};
use dh_dynamics::{
    BaseMomentumConfig, JointMonitor, JointMonitorConfig, RobotDynamics, RuntimeRobot,
    SensorSampling, Wrench,
};
use dh_identification::log::{read_log, DerivativeFilter};
use dh_identification::{identify_combined_log, CombinedLogIdentification, CombinedOptions};
use std::fmt::Write as _;

mod base_side;

use base_side::{on_the_clock, period_mean};
pub use base_side::{MomentumBase, Positions};

/// How often each trial is replayed with fresh noise.
pub const MEASURED_REPEATS: usize = 2;

/// The base momentum monitor's settings that the exact model needs on these signals: the gain
/// of 70/s (time constant 14 ms) and per-axis thresholds of about 6.5 times the exact model's
/// contact-free residual RMS on the worst force and moment axes (2.7 N on Fx, 6.2 N*m on Mz:
/// the motor encoders' quantisation through the momentum, `summary.json`'s
/// `residual_rms_contact_free`), plus 0.2 % of the momentum's rate of change for what a model
/// may miss in motion; the six axes together at 0.85 of that. No false alarm in the hour.
pub fn measured_config() -> BaseMomentumConfig {
    BaseMomentumConfig {
        gain: 70.0,
        sampling: SensorSampling::PeriodMean,
        force_threshold: 18.0,
        moment_threshold: 40.0,
        dynamic_fraction: 0.002,
        combined_threshold: 0.85,
        debounce_samples: 2,
        impulse_window: 0.15,
        ..BaseMomentumConfig::default()
    }
}

/// The bound: the settings for the exact model with the dataset's exact positions instead of
/// the encoders' (the residual is then the sensor's noise alone, 0.8 N and N*m RMS at 50/s),
/// thresholds at 10 times that.
pub fn exact_positions_config() -> BaseMomentumConfig {
    BaseMomentumConfig {
        gain: 50.0,
        force_threshold: 8.0,
        moment_threshold: 8.0,
        dynamic_fraction: 0.001,
        ..measured_config()
    }
}

/// One model's evaluation.
pub struct MeasuredRun {
    pub results: FusedResults,
    /// The base monitor's residual RMS per axis over the contact-free cycles (N, N*m).
    pub residual_rms: [f64; 6],
}

/// The whole study.
pub struct MeasuredStudy {
    pub config: BaseMomentumConfig,
    pub fit: CombinedLogIdentification,
    pub notes: Vec<String>,
    pub exact: MeasuredRun,
    pub identified: MeasuredRun,
    /// The exact model with the simulation's exact positions ([`exact_positions_config`]):
    /// what the encoders' quantisation costs.
    pub bound: MeasuredRun,
    pub repeats: usize,
    pub peak: [f64; N],
}

/// The dataset's excitation as the real sensor, the motor encoders and the drives measure
/// it, logged as a controller logs its samples (`t, q, qd, tau` at each sample instant, the
/// torque the one applied from there on) with the sensor's readings interpolated to those
/// instants: the mean of the two periods that meet there, which is the sensor's mean over
/// the two steps around the instant, as the reader's central differences take the
/// acceleration there. (Rows at the steps' middles instead, each with its step's torque and
/// mean, fit the sensor as well but show the friction at the middle's velocity, while the
/// drives apply it at the step's start: a smoothing twice the true one on joint 6.)
fn excitation_log(data: &Dataset, peak: &[f64; N], seed: u64) -> Result<String, String> {
    let rows = (data.identification.as_ref()).ok_or("the dataset has no identification run")?;
    let mut sensor = Measurement::new(seed);
    let mut drives = DriveMeasurement::new(seed ^ 0x5eed, peak);
    let mut text = String::from("t");
    for prefix in ["q", "qd", "tau"] {
        for i in 1..=N {
            let _ = write!(text, ",{prefix}{i}");
        }
    }
    text.push_str(",fx,fy,fz,mx,my,mz\n");
    // The previous sample, waiting for the reading of the period that starts there.
    struct Waiting {
        t: f64,
        q: [f64; N],
        qd: [f64; N],
        tau: [f64; N],
        /// The mean over the period that ends at it.
        reading: Wrench,
    }
    let mut waiting: Option<Waiting> = None;
    for r in rows {
        let d = r.drive.as_ref().ok_or("a row without drive columns")?;
        let q = DriveMeasurement::position(&r.q);
        let qd = drives.velocity(&r.q, &d.qd, SAMPLE_PERIOD);
        let tau = drives.torque(&d.tau);
        // The mean over the period ending at this row.
        let reading = sensor.sensor(&period_mean(r), on_the_clock(r.t));
        if let Some(w) = waiting {
            let _ = write!(text, "{}", w.t);
            for v in w.q.iter().chain(&w.qd).chain(&w.tau) {
                let _ = write!(text, ",{v}");
            }
            for v in ((w.reading + reading) * 0.5).to_array() {
                let _ = write!(text, ",{v}");
            }
            text.push('\n');
        }
        waiting = Some(Waiting {
            t: on_the_clock(r.t),
            q,
            qd,
            tau,
            reading,
        });
    }
    Ok(text)
}

/// The file's robot with the simulated drives: the dataset's friction, no armature or offset.
fn with_true_drives(
    robot: &dh_dynamics::Robot,
    index: &serde_json::Value,
) -> Result<dh_dynamics::Robot, String> {
    let f = &index["friction"];
    let viscous: [f64; N] = numbers(&f["viscous_nm_s_per_rad"], "friction.viscous_nm_s_per_rad")?;
    let coulomb: [f64; N] = numbers(&f["coulomb_nm"], "friction.coulomb_nm")?;
    let smoothing = f["smooth_rad_s"]
        .as_f64()
        .ok_or("drives/index.json: no smooth_rad_s")?;
    let mut robot = robot.clone();
    for (i, joint) in robot.joints.iter_mut().enumerate() {
        joint.drive = Drive {
            armature: 0.0,
            friction: Friction {
                viscous: viscous[i],
                coulomb: coulomb[i],
                offset: 0.0,
                smoothing,
            },
        };
    }
    Ok(robot)
}

/// The joint monitor's settings: the fused study's ([`crate::drives::joint_config`]).
fn joint_settings(peak: &[f64; N]) -> JointMonitorConfig<N> {
    crate::drives::joint_config(peak)
}

impl MeasuredStudy {
    /// The model identified, then every trial `repeats` times and `free_seconds`
    /// contact-free with the exact and with the identified model, against `robot` (the robot
    /// file's model) as the truth.
    pub fn run(
        robot: &dh_dynamics::Robot,
        repeats: usize,
        free_seconds: f64,
    ) -> Result<Self, String> {
        Self::run_with(robot, measured_config(), repeats, free_seconds)
    }

    /// [`run`](Self::run) with the base monitor's settings `config`.
    pub fn run_with(
        robot: &dh_dynamics::Robot,
        config: BaseMomentumConfig,
        repeats: usize,
        free_seconds: f64,
    ) -> Result<Self, String> {
        let dir = COLLISION_DRIVES;
        let index: serde_json::Value = serde_json::from_slice(
            &std::fs::read(format!("{dir}/index.json")).map_err(|e| format!("{dir}: {e}"))?,
        )
        .map_err(|e| format!("{dir}/index.json: {e}"))?;
        let peak: [f64; N] = numbers(&index["peak_drive_torque_nm"], "peak_drive_torque_nm")?;
        let data = load_collision(dir, Sensor::Ideal)?;
        let text = excitation_log(&data, &peak, 2051)?;
        let log = read_log("excitation.csv", &text, N, &DerivativeFilter::default())
            .map_err(|e| e.to_string())?;
        let fit = identify_combined_log(robot, &log, 0.0, &CombinedOptions::default())?;
        let truth =
            RuntimeRobot::<N>::new(with_true_drives(robot, &index)?).map_err(|e| e.to_string())?;
        let identified =
            RuntimeRobot::<N>::new(fit.identified.robot.clone()).map_err(|e| e.to_string())?;
        let evaluate = |model: &RuntimeRobot<N>,
                        config: BaseMomentumConfig,
                        positions: Positions|
         -> Result<MeasuredRun, String> {
            let joint = JointMonitor::with_drives(model.clone(), joint_settings(&peak))
                .map_err(|e| e.to_string())?;
            let rest = &data.free[0][..200.min(data.free[0].len())];
            let monitors = |seed: u64| {
                let base = MomentumBase::new(model.clone(), config, positions, seed, rest);
                Monitors::with_base(base, seed, &peak, joint.clone())
            };
            Ok(MeasuredRun {
                results: evaluate_fused_with(&data, robot, monitors, 2052, repeats, free_seconds),
                residual_rms: residual_rms(model, config, positions, &data, rest),
            })
        };
        Ok(MeasuredStudy {
            config,
            exact: evaluate(&truth, config, Positions::MotorEncoders)?,
            identified: evaluate(&identified, config, Positions::MotorEncoders)?,
            bound: evaluate(&truth, exact_positions_config(), Positions::Exact)?,
            notes: log.notes(),
            fit,
            repeats,
            peak,
        })
    }

    /// Whether the identified model keeps the exact model's thresholds without false alarms:
    /// the base monitor's (`base`) or the joint monitor's.
    pub fn exact_thresholds_suffice(&self, base: bool) -> bool {
        let quiet = |r: &FusedResults| match base {
            true => r.false_positives == r.false_positives_joint,
            false => r.false_positives_joint == 0,
        };
        quiet(&self.exact.results) && quiet(&self.identified.results)
    }

    pub fn report(&self, out: &mut String) {
        outln!(
            out,
            "\nMeasured signals only (real sensor: period mean, {} ms late; motor encoders; drive torques), \
             base momentum monitor and joint monitor on one identified file, {} noise draws per trial",
            SENSOR_LATENCY * 1e3,
            self.repeats
        );
        let c = &self.config;
        outln!(
            out,
            "  base momentum monitor: gain {} /s, thresholds {} N, {} N*m, {} of the momentum's rate",
            c.gain, c.force_threshold, c.moment_threshold, c.dynamic_fraction
        );
        let show = |v: &[f64; 6]| v.map(|x| format!("{x:.2}")).join(" ");
        let runs = [
            ("exact model", &self.exact),
            ("identified model", &self.identified),
            ("bound: exact model, the simulation's exact positions (no encoder), 8 N / 8 N*m at 50/s", &self.bound),
        ];
        for (name, run) in runs {
            outln!(
                out,
                " {name}: contact-free residual RMS {}",
                show(&run.residual_rms)
            );
            write_detection(out, &run.results);
            write_localisation(out, &run.results);
        }
        let verdict = |base| match self.exact_thresholds_suffice(base) {
            true => "no false alarm (they suffice)",
            false => "false alarms (they do not suffice)",
        };
        outln!(
            out,
            "  the identified model with the exact model's thresholds: base monitor {}, joint monitor {}",
            verdict(true),
            verdict(false)
        );
    }

    /// `summary.json`'s `collision_measured`: the keys of `collision_fused` for the identified
    /// model, the exact model's beside under `exact_model`.
    pub fn summary(&self) -> serde_json::Value {
        let c = &self.config;
        let mut measured = detection_summary(&self.identified.results);
        measured.insert(
            "residual_rms_contact_free".into(),
            self.identified.residual_rms.to_vec().into(),
        );
        let mut exact = detection_summary(&self.exact.results);
        exact.insert(
            "residual_rms_contact_free".into(),
            self.exact.residual_rms.to_vec().into(),
        );
        measured.insert("exact_model".into(), exact.into());
        let mut bound = detection_summary(&self.bound.results);
        bound.insert(
            "residual_rms_contact_free".into(),
            self.bound.residual_rms.to_vec().into(),
        );
        let b = exact_positions_config();
        bound.insert(
            "what".into(),
            format!(
                "the exact model with the simulation's exact positions instead of the motor encoders', gain {} /s, thresholds {} N, {} N*m: what the encoders' quantisation costs",
                b.gain, b.force_threshold, b.moment_threshold
            )
            .into(),
        );
        measured.insert("bound_exact_positions".into(), bound.into());
        let suffice = self.exact_thresholds_suffice(true) && self.exact_thresholds_suffice(false);
        measured.insert("exact_model_thresholds_suffice".into(), suffice.into());
        measured.insert(
            "exact_model_thresholds_suffice_base_monitor".into(),
            self.exact_thresholds_suffice(true).into(),
        );
        measured.insert(
            "exact_model_thresholds_suffice_joint_monitor".into(),
            self.exact_thresholds_suffice(false).into(),
        );
        measured.insert("noise_repeats".into(), self.repeats.into());
        let fit = &self.fit.identified;
        measured.insert(
            "model".into(),
            serde_json::json!({
                "identified_by": "identify_combined_log (dh identify --from both) on the excitation as measured: real sensor, motor encoders, drive torques",
                "sensor_offset": fit.sensor_offset.to_array().to_vec(),
                "sensor_rms_after": fit.sensor_rms_after.to_vec(),
                "torque_rms_after": fit.torque_rms_after,
                "armature": fit.robot.joints.iter().map(|j| j.drive.armature).collect::<Vec<_>>(),
                "viscous_nm_s_per_rad": fit.robot.joints.iter().map(|j| j.drive.friction.viscous).collect::<Vec<_>>(),
                "coulomb_nm": fit.robot.joints.iter().map(|j| j.drive.friction.coulomb).collect::<Vec<_>>(),
                "smoothing_rad_s": fit.robot.joints.iter().map(|j| j.drive.friction.smoothing).collect::<Vec<_>>(),
                "offset_nm": fit.robot.joints.iter().map(|j| j.drive.friction.offset).collect::<Vec<_>>(),
                "log_notes": self.notes,
            }),
        );
        measured.insert(
            "base_monitor".into(),
            serde_json::json!({
                "kind": "BaseMomentumMonitor, SensorSampling::PeriodMean, velocities by the central difference of the motor encoders",
                "gain_per_s": c.gain,
                "force_threshold_n": c.force_threshold,
                "moment_threshold_nm": c.moment_threshold,
                "dynamic_fraction": c.dynamic_fraction,
                "combined_threshold": c.combined_threshold,
                "debounce_samples": c.debounce_samples,
            }),
        );
        measured.insert(
            "signals".into(),
            serde_json::json!({
                "sensor": "mean over each 1 ms period, 1 ms latency, noise 5 N / 5 N*m, 16-bit converter, offset and drift",
                "sensor_latency_s": SENSOR_LATENCY,
                "encoders": "motor encoders, 2^20 counts per motor turn behind a 150:1 gear",
                "torque_noise_of_peak": TORQUE_NOISE,
                "peak_torque_nm": self.peak.to_vec(),
            }),
        );
        serde_json::json!({ "collision_measured": measured })
    }
}

/// The base monitor's residual RMS per axis over the contact-free cycles, as the study
/// measures them (one noise draw).
fn residual_rms<R: RobotDynamics<N> + Clone>(
    model: &R,
    config: BaseMomentumConfig,
    positions: Positions,
    data: &Dataset,
    rest: &[Row],
) -> [f64; 6] {
    // Nothing raised here may hold the residual: the observer runs freely.
    let config = BaseMomentumConfig {
        force_threshold: 1e9,
        moment_threshold: 1e9,
        ..config
    };
    let mut base = MomentumBase::new(model.clone(), config, positions, 2053, rest);
    let mut rms = RootMeanSquare::default();
    for cycle in &data.free {
        base.new_recording();
        for row in cycle {
            base.sample(row.t, row, &DriveMeasurement::position(&row.q), &[0.0; N]);
            if base.monitor.health() == dh_dynamics::Health::Detecting {
                rms.add(&base.monitor.residual().to_array(), 1.0);
            }
        }
    }
    rms.value()
}
