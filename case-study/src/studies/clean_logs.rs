//! Identification against what the data allow: clean logs of arms off their files (masses
//! +-5 %, centres of mass +-20 mm, principal moments +-20 %), a 30 s multi-sine at 1 kHz with
//! sensor noise 0.1 N / 0.01 N*m, with and without a constant sensor offset; three seeds of a
//! 6-joint arm (the KUKA) and a 7-joint one (the Panda). Each log (CSV text, `t, q, qd, qdd,
//! fx..mz`, then 10 s of a different motion) goes through `dh identify`'s path; on the held-out
//! motion, the identified file's error against the noise-free truth is compared with that of
//! plain least squares on the same rows (no prior, no physical constraint) and with the noise.
//! The base sensor cannot weigh the robot: the report names the total mass as confounded with
//! the Fz offset, and the file's total mass is kept, with the offset carrying the difference.

use crate::stats::RootMeanSquare;
use dh_dynamics::model::{reference, Chain};
use dh_dynamics::nalgebra::{Matrix3, Vector3};
use dh_dynamics::{Robot, Wrench};
use dh_identification::excitation::{design, ExcitationConfig};
use dh_identification::log::{read_log, DerivativeFilter};
use dh_identification::{identify_log, prediction_rms, LogIdentificationConfig, Sample};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::fmt::Write as _;

pub const ARMS: [&str; 2] = ["kuka_kr1000.yaml", "franka_panda.yaml"];
pub const SEEDS: [u64; 3] = [1, 2, 3];
pub const NOISE: [f64; 6] = [0.1, 0.1, 0.1, 0.01, 0.01, 0.01];
pub const OFFSET: [f64; 6] = [3.0, -2.0, 40.0, 1.0, 0.5, -0.7];
const RATE: f64 = 1000.0;
const TRAINING_ROWS: usize = 30_000;
const HELD_OUT_ROWS: usize = 10_000;
/// The goals: at most 1.5x least squares' held-out error and half the noise, per axis.
pub const GOAL_OVER_LEAST_SQUARES: f64 = 1.5;
pub const GOAL_OVER_NOISE: f64 = 0.5;

/// One identification and what it predicts of the motion it never saw.
pub struct Case {
    pub arm: &'static str,
    pub seed: u64,
    pub with_offset: bool,
    pub held_out: [f64; 6],
    pub held_out_least_squares: [f64; 6],
    pub confounded: Vec<String>,
    pub total_mass: [f64; 3],
    /// Found, and what it should be: the offset plus the weight the file does not know.
    pub fz_offset: [f64; 2],
    pub condition_number: f64,
    pub constrained: Option<usize>,
}

pub struct CleanLogStudy {
    pub cases: Vec<Case>,
}

/// The file's robot off by the study's errors (principal moments scaled apart in the
/// principal frame, redrawn until the triangle inequality holds).
pub fn perturbed(robot: &Robot, seed: u64) -> Robot {
    let mut rng = ChaCha8Rng::seed_from_u64(0xc1ea_0000 + seed);
    let mut truth = robot.clone();
    for joint in &mut truth.joints {
        let link = &mut joint.link;
        if link.mass == 0.0 {
            continue;
        }
        link.mass *= 1.0 + rng.random_range(-0.05..0.05);
        link.com += Vector3::from_fn(|_, _| rng.random_range(-0.02..0.02));
        let eigen = link.inertia.matrix().symmetric_eigen();
        loop {
            let moments = eigen
                .eigenvalues
                .map(|m| m * (1.0 + rng.random_range(-0.2..0.2)));
            let (a, b, c) = (moments[0], moments[1], moments[2]);
            if a + b >= c && b + c >= a && a + c >= b {
                let v = eigen.eigenvectors;
                let tensor: Matrix3<f64> = v * Matrix3::from_diagonal(&moments) * v.transpose();
                link.inertia = dh_dynamics::model::Inertia::from_matrix(&tensor);
                break;
            }
        }
    }
    truth
}

fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    let (u, v): (f64, f64) = (rng.random_range(1e-300..1.0), rng.random());
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

fn run_case(file: &Robot, arm: &'static str, seed: u64, with_offset: bool) -> Result<Case, String> {
    let truth = perturbed(file, seed);
    let chain = Chain::new(&truth);
    let offset = if with_offset { OFFSET } else { [0.0; 6] };
    let config = |seed| ExcitationConfig {
        candidates: 100,
        seed,
        ..ExcitationConfig::default()
    };
    let training = design(file, &config(seed), |_| {})?.excitation;
    let held_out = design(file, &config(seed + 100), |_| {})?.excitation;
    let states: Vec<[Vec<f64>; 3]> = (0..TRAINING_ROWS + HELD_OUT_ROWS)
        .map(|k| {
            let t = k as f64 / RATE;
            if k < TRAINING_ROWS {
                training.state(t)
            } else {
                held_out.state(t - TRAINING_ROWS as f64 / RATE)
            }
        })
        .collect();
    let truths: Vec<[f64; 6]> = states
        .iter()
        .map(|[q, qd, qdd]| {
            let w = reference(&chain, q, qd, qdd);
            let w = [w.force, w.moment];
            core::array::from_fn(|a| w[a / 3][a % 3] + offset[a])
        })
        .collect();
    let n = file.dof();
    let mut text = String::from("t");
    for prefix in ["q", "qd", "qdd"] {
        for i in 1..=n {
            let _ = write!(text, ",{prefix}{i}");
        }
    }
    text += ",fx,fy,fz,mx,my,mz\n";
    let mut rng = ChaCha8Rng::seed_from_u64(0x5e45_0000 + seed + u64::from(with_offset));
    for (k, (state, w)) in states.iter().zip(&truths).enumerate() {
        let values: Vec<String> = std::iter::once(k as f64 / RATE)
            .chain(state.iter().flatten().copied())
            .chain((0..6).map(|a| w[a] + NOISE[a] * gaussian(&mut rng)))
            .map(|v| v.to_string())
            .collect();
        text += &values.join(",");
        text.push('\n');
    }
    let log =
        read_log("clean.csv", &text, n, &DerivativeFilter::default()).map_err(|e| e.to_string())?;
    let fit = identify_log(
        file,
        &log,
        &LogIdentificationConfig {
            held_out: HELD_OUT_ROWS as f64 / (TRAINING_ROWS + HELD_OUT_ROWS) as f64,
            ..LogIdentificationConfig::default()
        },
    )?;
    let id = &fit.identified;
    let held_out_samples = states[TRAINING_ROWS..]
        .iter()
        .zip(&truths[TRAINING_ROWS..])
        .map(|(s, w)| Sample {
            q: &s[0],
            qd: &s[1],
            qdd: &s[2],
            wrench: Wrench::from_array(*w),
        });
    let errors = prediction_rms(file, held_out_samples, &[&id.fit(), &id.least_squares])?;
    // At rest the force is the weight alone: what the file does not know of it reads as Fz.
    let rest = vec![0.0; n];
    let weight_z = |robot: &Robot| reference(&Chain::new(robot), &rest, &rest, &rest).force.z;
    let unknown_weight = weight_z(&truth) - weight_z(file);
    Ok(Case {
        arm,
        seed,
        with_offset,
        held_out: errors[0],
        held_out_least_squares: errors[1],
        confounded: id.confounded(),
        total_mass: [file.total_mass(), id.robot.total_mass(), truth.total_mass()],
        fz_offset: [id.sensor_offset.force.z, offset[2] + unknown_weight],
        condition_number: id.condition_number,
        constrained: id.constrained,
    })
}

impl CleanLogStudy {
    pub fn run() -> Result<Self, String> {
        let mut cases = Vec::new();
        for arm in ARMS {
            let path = format!("{}/../robots/{arm}", env!("CARGO_MANIFEST_DIR"));
            let file = Robot::from_path(&path).map_err(|e| e.to_string())?;
            for seed in SEEDS {
                for with_offset in [true, false] {
                    cases.push(run_case(&file, arm, seed, with_offset)?);
                }
            }
        }
        Ok(CleanLogStudy { cases })
    }

    /// RMS per axis over every case's held-out rows (each case has as many).
    fn pooled(&self, values: impl Fn(&Case) -> [f64; 6]) -> [f64; 6] {
        let mut rms = RootMeanSquare::default();
        for case in &self.cases {
            rms.add(&values(case), HELD_OUT_ROWS as f64);
        }
        rms.value()
    }

    /// The largest ratio per axis over the cases.
    fn worst(&self, ratio: impl Fn(&Case, usize) -> f64) -> [f64; 6] {
        core::array::from_fn(|a| {
            self.cases
                .iter()
                .map(|c| ratio(c, a))
                .fold(0.0f64, f64::max)
        })
    }

    pub fn worst_over_least_squares(&self) -> [f64; 6] {
        self.worst(|c, a| c.held_out[a] / c.held_out_least_squares[a])
    }

    pub fn worst_over_noise(&self) -> [f64; 6] {
        self.worst(|c, a| c.held_out[a] / NOISE[a])
    }

    /// Confounded combinations, named once (they depend on the arm, not the seed).
    pub fn confounded(&self) -> Vec<String> {
        let mut names: Vec<String> = Vec::new();
        for case in &self.cases {
            for c in &case.confounded {
                let named = format!("{}: {c}", case.arm.trim_end_matches(".yaml"));
                if !names.contains(&named) {
                    names.push(named);
                }
            }
        }
        names
    }

    /// `summary.json`'s `identification` keys of this study.
    pub fn summary(&self) -> serde_json::Value {
        serde_json::json!({ "identification": {
            "heldout_rms": self.pooled(|c| c.held_out),
            "heldout_rms_least_squares": self.pooled(|c| c.held_out_least_squares),
            "confounded": self.confounded(),
            "clean_logs": {
                "conditions": "arms off their files by masses +-5 %, centres of mass +-20 mm, principal moments +-20 %; 30 s multi-sine at 1 kHz (q, qd, qdd logged), noise 0.1 N / 0.01 N*m, with and without a constant offset; held out: 10 s of another motion; errors against the noise-free truth",
                "arms": ARMS,
                "seeds": SEEDS,
                "noise": NOISE,
                "heldout_rms_worst_over_least_squares": self.worst_over_least_squares(),
                "heldout_rms_worst_over_noise": self.worst_over_noise(),
                "goal_over_least_squares": GOAL_OVER_LEAST_SQUARES,
                "goal_over_noise": GOAL_OVER_NOISE,
                "cases": self.cases.iter().map(|c| serde_json::json!({
                    "arm": c.arm,
                    "seed": c.seed,
                    "offset": c.with_offset,
                    "heldout_rms": c.held_out,
                    "heldout_rms_least_squares": c.held_out_least_squares,
                    "total_mass_file_identified_truth": c.total_mass,
                    "fz_offset_found_expected": c.fz_offset,
                    "condition_number": c.condition_number,
                    "constrained_newton_steps": c.constrained,
                })).collect::<Vec<_>>(),
            },
        }})
    }

    pub fn report(&self, out: &mut String) {
        let axes = |v: &[f64; 6]| v.map(|x| format!("{x:8.5}")).join(" ");
        outln!(out, "\n== Identification on clean logs: KUKA and Panda off their files, 3 seeds, with and without an offset");
        outln!(out, "held-out error against the truth, RMS over the cases   fx       fy       fz       mx       my       mz");
        outln!(
            out,
            "  identified file                              {}",
            axes(&self.pooled(|c| c.held_out))
        );
        outln!(
            out,
            "  plain least squares, same rows               {}",
            axes(&self.pooled(|c| c.held_out_least_squares))
        );
        let ratios = |v: [f64; 6]| v.map(|x| format!("{x:8.2}")).join(" ");
        outln!(
            out,
            "  worst case over least squares (goal <= {GOAL_OVER_LEAST_SQUARES}) {}",
            ratios(self.worst_over_least_squares())
        );
        outln!(
            out,
            "  worst case over the noise (goal <= {GOAL_OVER_NOISE})        {}",
            ratios(self.worst_over_noise())
        );
        outln!(
            out,
            "What the base cannot see (held at the file's values, the offset takes the rest):"
        );
        for name in self.confounded() {
            outln!(out, "  {name}");
        }
    }
}
