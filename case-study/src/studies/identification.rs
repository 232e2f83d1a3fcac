//! Identification from the controller's logs, of a robot further off its file than the
//! mismatched one: the simulated KUKA differs from its file by masses +-5 %, centres of mass
//! +-20 mm and inertias +-20 % (three seeds, `validation/identification_data.py`). Its 60 s
//! excitation, read as the controller logs it (encoder positions, the raw sensor with noise,
//! offset, drift and quantisation), goes through the code path of `dh identify` (the log read
//! from CSV text, the constrained fit) twice: from a log of positions alone (qd and qdd
//! estimated offline) and from one that also carries the controller's commanded velocity and
//! feed-forward acceleration (what the monitor is handed online). The production cycles,
//! which the fits never saw, are held out and read both ways; the simulated robot's true
//! parameters go through the same path, as the reference for what the parameters can do (the
//! rest is the state the log hands over, which no parameters fix). Then collision detection
//! with the identified models and the exact-model thresholds.

use crate::data::{load_collision, with_links, Dataset, Row, Sensor};
use crate::detection::{evaluate, DetectionResults};
use crate::measurement::Measurement;
use crate::settings::{exact_model_config, identified_model_config, HOUR, NOISE_REPEATS};
use crate::stats::RootMeanSquare;
use crate::N;
use dh_dynamics::{Robot, RuntimeRobot, Wrench};
use dh_identification::log::{read_log, DerivativeFilter, Log};
use dh_identification::{
    identify_log, residual_rms, residuals, IdentifyOptions, LogIdentification,
    LogIdentificationConfig,
};
use std::fmt::Write as _;

pub const IDENTIFICATION: &str =
    concat!(env!("CARGO_MANIFEST_DIR"), "/../validation/identification");
pub const SEEDS: [u64; 3] = [1, 2, 3];

/// Where a log's joint velocities and accelerations come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LoggedState {
    /// Encoder positions only: `dh identify` estimates qd and qdd (zero-phase filter).
    Encoders,
    /// The controller's commanded velocity and feed-forward acceleration logged beside the
    /// positions (`qd1..qd6`, `qdd1..qdd6`): what the collision monitor is handed online.
    Controller,
}

impl LoggedState {
    /// The other kind of log.
    pub fn other(self) -> LoggedState {
        match self {
            LoggedState::Controller => LoggedState::Encoders,
            LoggedState::Encoders => LoggedState::Controller,
        }
    }
}

pub const LOGGED_STATES: [LoggedState; 2] = [LoggedState::Controller, LoggedState::Encoders];

/// Held-out residual RMS per axis, as read from each kind of log.
#[derive(Clone, Copy, Debug, Default)]
pub struct Views {
    pub controller: [f64; 6],
    pub encoders: [f64; 6],
}

impl Views {
    pub fn get(&self, state: LoggedState) -> &[f64; 6] {
        match state {
            LoggedState::Controller => &self.controller,
            LoggedState::Encoders => &self.encoders,
        }
    }

    fn get_mut(&mut self, state: LoggedState) -> &mut [f64; 6] {
        match state {
            LoggedState::Controller => &mut self.controller,
            LoggedState::Encoders => &mut self.encoders,
        }
    }
}

/// The held-out residuals of every model the study compares.
#[derive(Clone, Copy, Debug, Default)]
pub struct HeldOut {
    /// The file's model, with the offset fitted alone to the same kind of training log.
    pub file: Views,
    pub identified_from_controller: Views,
    pub identified_from_encoders: Views,
    /// The simulated robot's own parameters, the offset fitted alone. Not quite a floor: the
    /// controller's logged qdd is not the robot's acceleration, so a fit to those logs can
    /// land a little below it.
    pub true_parameters: Views,
}

impl HeldOut {
    /// The model identified from `source`'s kind of log.
    pub fn identified_from(&self, source: LoggedState) -> &Views {
        match source {
            LoggedState::Controller => &self.identified_from_controller,
            LoggedState::Encoders => &self.identified_from_encoders,
        }
    }

    /// Every model's views, in the order of [`HeldOut::each_mut`].
    fn each(&self) -> [&Views; 4] {
        [
            &self.file,
            &self.identified_from_controller,
            &self.identified_from_encoders,
            &self.true_parameters,
        ]
    }

    fn each_mut(&mut self) -> [&mut Views; 4] {
        [
            &mut self.file,
            &mut self.identified_from_controller,
            &mut self.identified_from_encoders,
            &mut self.true_parameters,
        ]
    }

    /// The RMS over the rows of every part (each part's residual RMS and its rows).
    fn pooled<'a>(parts: impl Iterator<Item = (&'a HeldOut, usize)> + Clone) -> HeldOut {
        let mut pooled = HeldOut::default();
        for (m, views) in pooled.each_mut().into_iter().enumerate() {
            for state in LOGGED_STATES {
                let mut rms = RootMeanSquare::default();
                for (part, rows) in parts.clone() {
                    rms.add(part.each()[m].get(state), rows as f64);
                }
                *views.get_mut(state) = rms.value();
            }
        }
        pooled
    }
}

/// One simulated robot's two identifications and their held-out residuals.
pub struct SeedFits {
    /// From the log with the controller's qd and qdd.
    pub fit: LogIdentification,
    /// From the log of positions alone.
    pub fit_from_encoders: LogIdentification,
    /// The simulated robot: the file with the dataset's true inertial parameters.
    pub truth: Robot,
    pub held_out: HeldOut,
    pub held_out_rows: usize,
}

/// One simulated robot's identification and evaluation.
pub struct SeedResult {
    pub seed: u64,
    pub fits: SeedFits,
    /// Collision detection, in the order of [`Detection::ALL`].
    pub detection: Vec<DetectionResults>,
}

pub struct IdentificationStudy {
    pub seeds: Vec<SeedResult>,
    /// RMS over every seed's held-out rows.
    pub held_out: HeldOut,
}

/// The rows as the controller's log: `t, q1..q6` (encoders), with `Controller` its `qd1..qd6,
/// qdd1..qdd6`, and `fx..mz` (the raw sensor's `readings`).
fn log_text(rows: &[Row], readings: &[Wrench], state: LoggedState) -> String {
    let mut text = String::from("t,q1,q2,q3,q4,q5,q6,");
    if state == LoggedState::Controller {
        text += "qd1,qd2,qd3,qd4,qd5,qd6,qdd1,qdd2,qdd3,qdd4,qdd5,qdd6,";
    }
    text += "fx,fy,fz,mx,my,mz\n";
    for (r, w) in rows.iter().zip(readings) {
        let rates = match state {
            LoggedState::Controller => [r.qd, r.qdd].concat(),
            LoggedState::Encoders => Vec::new(),
        };
        let values: Vec<String> = std::iter::once(r.t)
            .chain(Measurement::encoder(&r.q))
            .chain(rates)
            .chain(w.to_array())
            .map(|v| v.to_string())
            .collect();
        let _ = writeln!(text, "{}", values.join(","));
    }
    text
}

/// Cut-off of the zero-phase filter for the excitation's log: its harmonics end at 0.5 Hz,
/// and the quantised encoders' noise in qdd grows with the cut-off to the 2.5th power (5 Hz
/// gave the smallest training residual of 2, 3, 5 and 20 Hz).
pub const EXCITATION_CUTOFF_HZ: f64 = 5.0;

/// For the production cycles, whose point-to-point moves reach further up: the default.
pub const PRODUCTION_CUTOFF_HZ: f64 = 20.0;

/// Both logs of `rows` (in the order of [`LOGGED_STATES`]), read by `dh identify`'s reader,
/// from one set of sensor readings.
fn logs(
    name: &str,
    rows: &[Row],
    sensor: &mut Measurement,
    cutoff_hz: f64,
) -> Result<[Log; 2], String> {
    let readings: Vec<Wrench> = rows.iter().map(|r| sensor.sensor(&r.wrench, r.t)).collect();
    let filter = DerivativeFilter { cutoff_hz };
    let [controller, encoders] = LOGGED_STATES.map(|state| {
        read_log(name, &log_text(rows, &readings, state), N, &filter).map_err(|e| e.to_string())
    });
    Ok([controller?, encoders?])
}

/// The offset fitted alone: the mean of what `robot` leaves in the log.
fn offset_alone(robot: &Robot, log: &Log) -> Result<Wrench, String> {
    let rows = residuals(robot, &Wrench::from_array([0.0; 6]), log, 0..log.t.len())?;
    let count = rows.len().max(1) as f64;
    Ok(Wrench::from_array(std::array::from_fn(|a| {
        rows.iter().map(|r| r[a]).sum::<f64>() / count
    })))
}

/// Identifies the simulated robot of `data` (seed `seed` of the sensor's noise) from both kinds
/// of log of its excitation, and reads the held-out cycles both ways.
pub fn fit_seed(seed: u64, data: &Dataset, file: &Robot) -> Result<SeedFits, String> {
    let excitation = data
        .identification
        .as_ref()
        .ok_or("the dataset has no excitation run")?;
    let truth = with_links(
        file,
        data.simulated_links
            .as_deref()
            .ok_or("the dataset does not say how the simulated robot differs from its file")?,
    )?;
    let mut sensor = Measurement::new(3000 + seed);
    let training = logs(
        "identification.csv",
        excitation,
        &mut sensor,
        EXCITATION_CUTOFF_HZ,
    )?;
    let config = LogIdentificationConfig {
        held_out: 0.0,
        options: IdentifyOptions::default(),
    };
    let [fit, fit_from_encoders] = training
        .each_ref()
        .map(|log| identify_log(file, log, &config));
    let (fit, fit_from_encoders) = (fit?, fit_from_encoders?);
    // Per kind of log, in the order of LOGGED_STATES.
    let fits = [&fit, &fit_from_encoders];
    let [controller_offset, encoders_offset] =
        training.each_ref().map(|log| offset_alone(&truth, log));
    let true_offsets = [controller_offset?, encoders_offset?];
    // The held-out production cycles, measured by the same sensor (its noise draws go on; its
    // drift is at each cycle's own time), read both ways; each cycle's RMS and its rows.
    let mut cycles = Vec::new();
    for (k, cycle) in data.free.iter().enumerate() {
        let held = logs(
            &format!("production_{k}.csv"),
            cycle,
            &mut sensor,
            PRODUCTION_CUTOFF_HZ,
        )?;
        let rows = cycle.len();
        let mut rms = HeldOut::default();
        for (v, (state, log)) in LOGGED_STATES.into_iter().zip(&held).enumerate() {
            let models = [
                (file, &fits[v].identified.file_offset),
                (&fit.identified.robot, &fit.identified.sensor_offset),
                (
                    &fit_from_encoders.identified.robot,
                    &fit_from_encoders.identified.sensor_offset,
                ),
                (&truth, &true_offsets[v]),
            ];
            for (views, (robot, offset)) in rms.each_mut().into_iter().zip(models) {
                *views.get_mut(state) = residual_rms(robot, offset, log, 0..rows)?;
            }
        }
        cycles.push((rms, rows));
    }
    Ok(SeedFits {
        fit,
        fit_from_encoders,
        truth,
        held_out: HeldOut::pooled(cycles.iter().map(|(rms, rows)| (rms, *rows))),
        held_out_rows: cycles.iter().map(|(_, rows)| rows).sum(),
    })
}

fn seed_result(seed: u64, data: &Dataset, file: &Robot) -> Result<SeedResult, String> {
    let fits = fit_seed(seed, data, file)?;
    let detection = Detection::ALL
        .iter()
        .enumerate()
        .map(|(k, which)| {
            let (robot, config) = match which {
                Detection::File => (file, exact_model_config()),
                Detection::Identified => (&fits.fit.identified.robot, exact_model_config()),
                Detection::IdentifiedFromEncoders => (
                    &fits.fit_from_encoders.identified.robot,
                    exact_model_config(),
                ),
                Detection::TrueParameters => (&fits.truth, exact_model_config()),
                Detection::IdentifiedRaised => {
                    (&fits.fit.identified.robot, identified_model_config())
                }
            };
            let model = RuntimeRobot::<N>::new(robot.clone()).map_err(|e| e.to_string())?;
            let noise_seed = 4000 + 100 * k as u64 + seed;
            Ok(evaluate(
                &model,
                data,
                file,
                config,
                noise_seed,
                NOISE_REPEATS,
                HOUR,
            ))
        })
        .collect::<Result<Vec<_>, String>>()?;
    Ok(SeedResult {
        seed,
        fits,
        detection,
    })
}

/// A model and thresholds the monitor runs with, on every seed's contacts and hour.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Detection {
    /// The file's model, the exact-model thresholds.
    File,
    /// Identified from the controller's logs, the exact-model thresholds (the goal).
    Identified,
    /// Identified from positions alone, the exact-model thresholds.
    IdentifiedFromEncoders,
    /// The simulated robot's own parameters, the exact-model thresholds: the bound.
    TrueParameters,
    /// Identified from the controller's logs, the thresholds for the residual the controller
    /// itself leaves ([`identified_model_config`]).
    IdentifiedRaised,
}

impl Detection {
    pub const ALL: [Detection; 5] = [
        Detection::File,
        Detection::Identified,
        Detection::IdentifiedFromEncoders,
        Detection::TrueParameters,
        Detection::IdentifiedRaised,
    ];

    fn describe(self) -> &'static str {
        match self {
            Detection::File => "file model, exact-model thresholds",
            Detection::Identified => "identified (controller's state), exact-model thresholds",
            Detection::IdentifiedFromEncoders => {
                "identified (positions alone), exact-model thresholds"
            }
            Detection::TrueParameters => "true parameters, exact-model thresholds",
            Detection::IdentifiedRaised => {
                "identified (controller's state), thresholds 32 N / 55 N*m + 0.005"
            }
        }
    }
}

impl SeedResult {
    pub fn results(&self, which: Detection) -> &DetectionResults {
        let k = Detection::ALL.iter().position(|&d| d == which).unwrap_or(0);
        &self.detection[k]
    }
}

impl IdentificationStudy {
    pub fn run(file: &Robot, sensor: Sensor) -> Result<Self, String> {
        let mut seeds = Vec::new();
        for seed in SEEDS {
            let data = load_collision(&format!("{IDENTIFICATION}/seed{seed}"), sensor)?;
            seeds.push(seed_result(seed, &data, file)?);
        }
        let held_out = HeldOut::pooled(
            seeds
                .iter()
                .map(|s| (&s.fits.held_out, s.fits.held_out_rows)),
        );
        Ok(IdentificationStudy { seeds, held_out })
    }

    /// Contacts of 100 N detected with `model`, over every seed.
    pub fn detection_rate_100n(&self, which: Detection) -> f64 {
        let (hit, all) = self.seeds.iter().fold((0.0, 0.0), |(h, a), s| {
            let r = s.results(which);
            let trials: usize = r
                .by_force
                .iter()
                .filter(|f| f.force_n == 100.0)
                .map(|f| f.detections().trials)
                .sum();
            (
                h + r.detection_rate(100.0).unwrap_or(0.0) * trials as f64,
                a + trials as f64,
            )
        });
        hit / all.max(1.0)
    }

    pub fn false_positives(&self, which: Detection) -> usize {
        self.seeds
            .iter()
            .map(|s| s.results(which).false_positives)
            .sum()
    }

    pub fn seconds_in_alarm(&self, which: Detection) -> f64 {
        self.seeds
            .iter()
            .map(|s| s.results(which).seconds_in_alarm)
            .sum()
    }

    pub fn collision_free_seconds(&self) -> f64 {
        self.seeds
            .iter()
            .map(|s| s.results(Detection::Identified).collision_free_seconds)
            .sum()
    }

    fn detection_json(&self, which: Detection) -> serde_json::Value {
        serde_json::json!({
            "detection_rate_100n": self.detection_rate_100n(which),
            "false_positives": self.false_positives(which),
            "seconds_in_alarm": self.seconds_in_alarm(which),
            "collision_free_seconds": self.collision_free_seconds(),
        })
    }

    fn residuals_json(&self, state: LoggedState) -> serde_json::Value {
        let noise = Measurement::SIGMA;
        let h = &self.held_out;
        let (before, after) = (h.file.get(state), h.identified_from(state).get(state));
        serde_json::json!({
            "residual_rms_before": before,
            "residual_rms_after": after,
            "residual_rms_true_parameters": h.true_parameters.get(state),
            "after_over_noise": std::array::from_fn::<f64, 6, _>(|a| after[a] / noise[a]),
            "true_parameters_over_noise": std::array::from_fn::<f64, 6, _>(|a| h.true_parameters.get(state)[a] / noise[a]),
        })
    }

    /// `summary.json`'s `identification`.
    pub fn summary(&self) -> serde_json::Value {
        let mut summary = serde_json::json!({
            "simulated_errors": "per link: mass +-5 %, centre of mass +-20 mm, principal moments +-20 %; sensor offset, noise 5 N / 5 N*m, drift, quantisation",
            "seeds": SEEDS,
            "excitation_seconds": 60.0,
            "held_out": "one cycle of each production trajectory per seed, never seen by the fit",
            "logged_state": "the controller's commanded qd and feed-forward qdd logged beside the encoder positions, in the excitation's log and the held-out cycles' (what the monitor is handed)",
            "sensor_noise": Measurement::SIGMA,
            "goal_after_over_noise": 1.2,
            "condition_number": self.seeds.iter().map(|s| s.fits.fit.identified.condition_number).collect::<Vec<_>>(),
            "base_parameters": self.seeds.first().map(|s| s.fits.fit.identified.base.len()),
            "constrained_solve": self.seeds.iter().map(|s| s.fits.fit.identified.constrained.is_some()).collect::<Vec<_>>(),
            "identified_model_exact_thresholds": self.detection_json(Detection::Identified),
            "file_model_exact_thresholds": self.detection_json(Detection::File),
            "true_parameters_exact_thresholds": self.detection_json(Detection::TrueParameters),
            "identified_model_controller_thresholds": self.detection_json(Detection::IdentifiedRaised),
            "encoders_only": {
                "logged_state": "encoder positions alone; qd and qdd estimated by dh identify's zero-phase filter (5 Hz for the excitation, 20 Hz for the production cycles)",
                "identified_model_exact_thresholds": self.detection_json(Detection::IdentifiedFromEncoders),
            },
            "per_seed": self.seeds.iter().map(|s| serde_json::json!({
                "seed": s.seed,
                "residual_rms_before": s.fits.held_out.file.controller,
                "residual_rms_after": s.fits.held_out.identified_from_controller.controller,
                "residual_rms_true_parameters": s.fits.held_out.true_parameters.controller,
                "training_rms_before": s.fits.fit.training_before,
                "training_rms_after": s.fits.fit.training_after,
                "training_rms_after_encoders_only": s.fits.fit_from_encoders.training_after,
                "sensor_offset": s.fits.fit.identified.sensor_offset.to_array(),
                "detection_rate_100n": s.results(Detection::Identified).detection_rate(100.0),
                "false_positives": s.results(Detection::Identified).false_positives,
                "file_model_false_positives": s.results(Detection::File).false_positives,
            })).collect::<Vec<_>>(),
        });
        for (key, value) in [
            (None, self.residuals_json(LoggedState::Controller)),
            (
                Some("encoders_only"),
                self.residuals_json(LoggedState::Encoders),
            ),
        ] {
            let target = match key {
                Some(k) => &mut summary[k],
                None => &mut summary,
            };
            if let (Some(target), serde_json::Value::Object(fields)) =
                (target.as_object_mut(), value)
            {
                target.extend(fields);
            }
        }
        serde_json::json!({ "identification": summary })
    }

    pub fn report(&self, out: &mut String) {
        let axes = |v: &[f64; 6]| v.map(|x| format!("{x:8.2}")).join(" ");
        let h = &self.held_out;
        outln!(out, "\n== Identification from the controller's logs: KUKA 5 % / 20 mm / 20 % off its file, 3 seeds, 60 s excitation");
        for (state, title) in [
            (
                LoggedState::Controller,
                "logs with the controller's qd, qdd (the monitor's view)",
            ),
            (
                LoggedState::Encoders,
                "logs of positions alone (qd, qdd estimated offline)",
            ),
        ] {
            outln!(out, "held-out residual RMS, {title}");
            outln!(
                out,
                "                                  fx       fy       fz       mx       my       mz"
            );
            outln!(
                out,
                "  file model               {}",
                axes(h.file.get(state))
            );
            outln!(
                out,
                "  identified, such logs    {}",
                axes(h.identified_from(state).get(state))
            );
            outln!(
                out,
                "  identified, other logs   {}",
                axes(h.identified_from(state.other()).get(state))
            );
            outln!(
                out,
                "  true parameters          {}",
                axes(h.true_parameters.get(state))
            );
        }
        for which in Detection::ALL {
            outln!(
                out,
                "{}: {:.1} % of 100 N contacts, {} false alarms ({:.1} s in alarm) in {:.0} s",
                which.describe(),
                100.0 * self.detection_rate_100n(which),
                self.false_positives(which),
                self.seconds_in_alarm(which),
                self.collision_free_seconds(),
            );
        }
    }
}
