//! Issue 11's evaluation: the simulated KUKA differs from its file by masses +-5 %, centres of
//! mass +-20 mm and inertias +-20 % (three seeds, `validation/identification_data.py`). Its
//! 60 s excitation, read as the controller logs it (encoder positions, the raw sensor with
//! noise, offset, drift and quantisation; no velocities or accelerations), goes through the
//! code path of `dh identify` (the log read from CSV text, qd and qdd estimated offline, the
//! constrained fit). The production cycles, which the fit never saw, are held out: their
//! residual RMS before (the file's model) and after (the identified one), read the same way.
//! Then collision detection with the identified model and the exact-model thresholds.

use crate::data::{load_collision, Dataset, Row};
use crate::evaluation::{evaluate, exact_model_config, Results, HOUR, NOISE_REPEATS};
use crate::measurement::Measurement;
use crate::N;
use dh_dynamics::model::identification::{
    identify_log, residual_rms, LogIdentification, LogIdentificationConfig, Prior,
};
use dh_dynamics::model::log::{read_log, DerivativeFilter, Log};
use dh_dynamics::{Robot, RuntimeRobot};
use std::fmt::Write as _;

pub const IDENTIFICATION: &str =
    concat!(env!("CARGO_MANIFEST_DIR"), "/../validation/identification");
pub const SEEDS: [u64; 3] = [1, 2, 3];

/// One simulated robot's identification and evaluation.
pub struct SeedResult {
    pub seed: u64,
    pub fit: LogIdentification,
    /// Over the production cycles (held out), per axis.
    pub held_out_before: [f64; 6],
    pub held_out_after: [f64; 6],
    /// The same with the controller's commanded qd and feed-forward qdd (the monitor's view).
    pub held_out_before_online: [f64; 6],
    pub held_out_after_online: [f64; 6],
    pub held_out_rows: usize,
    pub file_model: Results,
    pub identified_model: Results,
}

pub struct IdentificationStudy {
    pub seeds: Vec<SeedResult>,
    /// RMS over every seed's held-out rows.
    pub rms_before: [f64; 6],
    pub rms_after: [f64; 6],
    pub rms_before_online: [f64; 6],
    pub rms_after_online: [f64; 6],
}

/// The rows as the controller's log: `t, q1..q6` (encoders), `fx..mz` (the raw sensor).
fn log_text(rows: &[Row], sensor: &mut Measurement) -> String {
    let mut text = String::from("t,q1,q2,q3,q4,q5,q6,fx,fy,fz,mx,my,mz\n");
    for r in rows {
        let q = Measurement::encoder(&r.q);
        let w = sensor.sensor(&r.wrench, r.t);
        let values: Vec<String> = std::iter::once(r.t)
            .chain(q)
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

fn read(name: &str, text: &str, cutoff_hz: f64) -> Result<Log, String> {
    read_log(name, text, N, &DerivativeFilter { cutoff_hz }).map_err(|e| e.to_string())
}

/// The rows with the controller's commanded velocity and feed-forward acceleration as qd
/// and qdd: what the monitor is handed online.
fn controller_log(rows: &[Row], sensor: &mut Measurement) -> Log {
    let mut log = Log {
        t: Vec::new(),
        q: Vec::new(),
        qd: Vec::new(),
        qdd: Vec::new(),
        wrench: Vec::new(),
        lines: Vec::new(),
        estimated: dh_dynamics::model::log::Derivatives::Logged,
    };
    for (k, r) in rows.iter().enumerate() {
        log.t.push(r.t);
        log.q.push(Measurement::encoder(&r.q).to_vec());
        log.qd.push(r.qd.to_vec());
        log.qdd.push(r.qdd.to_vec());
        log.wrench.push(sensor.sensor(&r.wrench, r.t).to_array());
        log.lines.push(k + 2);
    }
    log
}

fn seed_result(seed: u64, data: &Dataset, file: &Robot) -> Result<SeedResult, String> {
    let excitation = data
        .identification
        .as_ref()
        .ok_or("the dataset has no excitation run")?;
    let mut sensor = Measurement::new(3000 + seed);
    let log = read(
        "identification.csv",
        &log_text(excitation, &mut sensor),
        EXCITATION_CUTOFF_HZ,
    )?;
    let config = LogIdentificationConfig {
        held_out: 0.0,
        prior: Prior {
            sensor_sigma: Measurement::SIGMA[0],
            ..Prior::default()
        },
    };
    let fit = identify_log(file, &log, &config)?;
    // The held-out production cycles, measured by the same sensor later on: offline (qd, qdd
    // from the encoders) and as the monitor sees them (the controller's qd and qdd).
    let mut sums = [[0.0; 6]; 4];
    let mut count = 0usize;
    for (k, cycle) in data.free.iter().enumerate() {
        let offline = read(
            &format!("production_{k}.csv"),
            &log_text(cycle, &mut sensor),
            PRODUCTION_CUTOFF_HZ,
        )?;
        let online = controller_log(cycle, &mut sensor);
        let rows = offline.t.len();
        let models = [
            (file, &fit.identified.file_offset, &offline),
            (
                &fit.identified.robot,
                &fit.identified.sensor_offset,
                &offline,
            ),
            (file, &fit.identified.file_offset, &online),
            (
                &fit.identified.robot,
                &fit.identified.sensor_offset,
                &online,
            ),
        ];
        for (sum, (robot, offset, log)) in sums.iter_mut().zip(models) {
            for (s, r) in sum
                .iter_mut()
                .zip(residual_rms(robot, offset, log, 0..rows))
            {
                *s += r * r * rows as f64;
            }
        }
        count += rows;
    }
    let [before, after, before_online, after_online] =
        sums.map(|sum| sum.map(|s| (s / count.max(1) as f64).sqrt()));
    let identified =
        RuntimeRobot::<N>::new(fit.identified.robot.clone()).map_err(|e| e.to_string())?;
    let config = exact_model_config();
    let file_runtime = RuntimeRobot::<N>::new(file.clone()).map_err(|e| e.to_string())?;
    Ok(SeedResult {
        seed,
        held_out_before: before,
        held_out_after: after,
        held_out_before_online: before_online,
        held_out_after_online: after_online,
        held_out_rows: count,
        file_model: evaluate(
            &file_runtime,
            data,
            file,
            config,
            4000 + seed,
            NOISE_REPEATS,
            HOUR,
        ),
        identified_model: evaluate(
            &identified,
            data,
            file,
            config,
            4100 + seed,
            NOISE_REPEATS,
            HOUR,
        ),
        fit,
    })
}

impl IdentificationStudy {
    pub fn run(file: &Robot) -> Result<Self, String> {
        let mut seeds = Vec::new();
        for seed in SEEDS {
            let data = load_collision(&format!("{IDENTIFICATION}/seed{seed}"))?;
            seeds.push(seed_result(seed, &data, file)?);
        }
        let total: usize = seeds.iter().map(|s| s.held_out_rows).sum();
        let pool = |pick: fn(&SeedResult) -> [f64; 6]| -> [f64; 6] {
            std::array::from_fn(|a| {
                let sum: f64 = seeds
                    .iter()
                    .map(|s| pick(s)[a].powi(2) * s.held_out_rows as f64)
                    .sum();
                (sum / total.max(1) as f64).sqrt()
            })
        };
        Ok(IdentificationStudy {
            rms_before: pool(|s| s.held_out_before),
            rms_after: pool(|s| s.held_out_after),
            rms_before_online: pool(|s| s.held_out_before_online),
            rms_after_online: pool(|s| s.held_out_after_online),
            seeds,
        })
    }

    /// Contacts of 100 N detected with the identified models, over every seed.
    pub fn detection_rate_100n(&self, identified: bool) -> f64 {
        let (hit, all) = self.seeds.iter().fold((0.0, 0.0), |(h, a), s| {
            let r = if identified {
                &s.identified_model
            } else {
                &s.file_model
            };
            let trials: usize = r
                .by_force
                .iter()
                .filter(|f| f.force_n == 100.0)
                .map(|f| f.ramp.1 + f.impact.1)
                .sum();
            (
                h + r.detection_rate(100.0).unwrap_or(0.0) * trials as f64,
                a + trials as f64,
            )
        });
        hit / all.max(1.0)
    }

    pub fn false_positives(&self, identified: bool) -> usize {
        self.seeds
            .iter()
            .map(|s| {
                if identified {
                    s.identified_model.false_positives
                } else {
                    s.file_model.false_positives
                }
            })
            .sum()
    }

    pub fn collision_free_seconds(&self) -> f64 {
        self.seeds
            .iter()
            .map(|s| s.identified_model.collision_free_seconds)
            .sum()
    }

    pub fn summary(&self) -> serde_json::Value {
        let noise = Measurement::SIGMA;
        serde_json::json!({
            "simulated_errors": "per link: mass +-5 %, centre of mass +-20 mm, principal moments +-20 %; sensor offset, noise 5 N / 5 N*m, drift, quantisation",
            "seeds": SEEDS,
            "excitation_seconds": 60.0,
            "held_out": "one cycle of each production trajectory per seed, never seen by the fit",
            "residual_rms_before": self.rms_before,
            "residual_rms_after": self.rms_after,
            "residual_state": "qd and qdd estimated offline from the quantised encoders (zero-phase filter, 20 Hz); the excitation's at 5 Hz",
            "residual_rms_before_controller_state": self.rms_before_online,
            "residual_rms_after_controller_state": self.rms_after_online,
            "sensor_noise": noise,
            "after_over_noise": std::array::from_fn::<f64, 6, _>(|a| self.rms_after[a] / noise[a]),
            "goal_after_over_noise": 1.2,
            "condition_number": self.seeds.iter().map(|s| s.fit.identified.condition_number).collect::<Vec<_>>(),
            "base_parameters": self.seeds.first().map(|s| s.fit.identified.base.len()),
            "constrained_solve": self.seeds.iter().map(|s| s.fit.identified.constrained.is_some()).collect::<Vec<_>>(),
            "identified_model_exact_thresholds": {
                "detection_rate_100n": self.detection_rate_100n(true),
                "false_positives": self.false_positives(true),
                "collision_free_seconds": self.collision_free_seconds(),
            },
            "file_model_exact_thresholds": {
                "detection_rate_100n": self.detection_rate_100n(false),
                "false_positives": self.false_positives(false),
            },
            "per_seed": self.seeds.iter().map(|s| serde_json::json!({
                "seed": s.seed,
                "residual_rms_before": s.held_out_before,
                "residual_rms_after": s.held_out_after,
                "training_rms_before": s.fit.training_before,
                "training_rms_after": s.fit.training_after,
                "sensor_offset": s.fit.identified.sensor_offset.to_array(),
                "detection_rate_100n": s.identified_model.detection_rate(100.0),
                "false_positives": s.identified_model.false_positives,
                "file_model_false_positives": s.file_model.false_positives,
            })).collect::<Vec<_>>(),
        })
    }

    pub fn print(&self) {
        let axes = |v: &[f64; 6]| v.map(|x| format!("{x:8.2}")).join(" ");
        println!("\n== Identification (issue 11): KUKA 5 % / 20 mm / 20 % off its file, 3 seeds, 60 s excitation");
        println!("held-out residual RMS        fx       fy       fz       mx       my       mz");
        println!("  file model            {}", axes(&self.rms_before));
        println!("  identified            {}", axes(&self.rms_after));
        println!("  with the controller's qd, qdd (the monitor's view):");
        println!("  file model            {}", axes(&self.rms_before_online));
        println!("  identified            {}", axes(&self.rms_after_online));
        println!(
            "exact-model thresholds: identified {:.1} % of 100 N contacts, {} false alarms in {:.0} s; file model {:.1} %, {} false alarms",
            100.0 * self.detection_rate_100n(true),
            self.false_positives(true),
            self.collision_free_seconds(),
            100.0 * self.detection_rate_100n(false),
            self.false_positives(false)
        );
    }
}
