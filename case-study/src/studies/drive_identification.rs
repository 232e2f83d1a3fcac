//! Identification from joint torques on logs as controllers write them
//! (`validation/drive_identification_data.py`): a Panda with drives of a real Panda's size and
//! a KUKA KR 1000 with motor-side torques (current x torque constant x gear ratio), both off
//! their files' links, each log with jittering time stamps, rows repeating the one before,
//! rounded positions and the robot's own lagging velocity. Each log goes through what `dh
//! identify` runs: the text through `read_log` (whose notes are reported), then
//! `identify_torque_log` on the 15 s of excitation; the file's model, the identified one and
//! plain least squares then predict 6 s of another motion, read the same way.
//!
//! The goal is held-out RMS against the logged torques at most [`GOAL_OVER_NOISE`] times the
//! torque noise on every joint. Beside it, to tell where what is left comes from: the same
//! against the noise-free torques, the simulated robot's own parameters at the logged state
//! (what the log's state allows), and the fits at the simulated state (what the parameters
//! miss).

use dh_dynamics::model::drive::drive_torque;
use dh_dynamics::model::{reference, Chain, Drive, Friction, Inertia};
use dh_dynamics::nalgebra::{Matrix3, Vector3};
use dh_dynamics::Robot;
use dh_identification::log::{read_log, DerivativeFilter, Log};
use dh_identification::{
    identify_torque_log, torque_prediction_rms, TorqueLogIdentification, TorqueOptions,
    TorqueSample,
};

/// The logs and their `index.json`.
pub const DATA: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../validation/drive_identification"
);
/// The robots, by their name in `index.json`.
pub const ROBOTS: [&str; 2] = ["panda", "kuka"];
/// The goal: held-out RMS against the logged torques at most this times the noise, per joint.
pub const GOAL_OVER_NOISE: f64 = 1.15;
/// The derivative filter's cut-offs the logs are read with, Hz: `dh identify`'s default, and
/// the highest the logs' stalls allow (half a period over their 9 ms), where the qdd estimated
/// from the robot's qd follows the motion more closely.
pub const CUTOFFS: [f64; 2] = [20.0, 50.0];

/// Per joint, the held-out RMS of the three models the fit reports.
#[derive(Clone, Debug, Default)]
pub struct Models {
    pub file: Vec<f64>,
    pub identified: Vec<f64>,
    pub least_squares: Vec<f64>,
}

impl Models {
    fn from(mut rms: Vec<Vec<f64>>) -> Self {
        let least_squares = rms.pop().unwrap_or_default();
        let identified = rms.pop().unwrap_or_default();
        let file = rms.pop().unwrap_or_default();
        Models {
            file,
            identified,
            least_squares,
        }
    }

    fn json(&self) -> serde_json::Value {
        serde_json::json!({
            "file": self.file,
            "identified": self.identified,
            "least_squares": self.least_squares,
        })
    }
}

/// One robot's identification and what it predicts of the motion it never saw.
pub struct RobotCase {
    pub name: &'static str,
    /// The derivative filter's cut-off the logs were read with, Hz.
    pub cutoff_hz: f64,
    pub fit: TorqueLogIdentification,
    pub training_notes: Vec<String>,
    pub held_out_notes: Vec<String>,
    pub held_out_rows: usize,
    /// Repeated rows the reader found and those the simulation made, training then held out.
    pub repeated_rows_found: [usize; 2],
    pub repeated_rows_made: [usize; 2],
    /// The simulation's torque noise per joint (`index.json`).
    pub noise: Vec<f64>,
    /// Against the logged torques, at the logged state.
    pub held_out: Models,
    /// Against the noise-free torques, at the logged state.
    pub against_truth: Models,
    /// Against the noise-free torques, at the simulated state.
    pub at_true_state: Models,
    /// The simulated robot's own links and drives at the logged state: against the logged
    /// torques, and against the noise-free ones.
    pub true_parameters: Vec<f64>,
    pub true_parameters_against_truth: Vec<f64>,
    pub true_drives: Vec<Drive>,
}

impl RobotCase {
    pub fn over_noise(&self, rms: &[f64]) -> Vec<f64> {
        rms.iter().zip(&self.noise).map(|(r, s)| r / s).collect()
    }

    /// Whether the identified file meets the goal on every joint.
    pub fn goal_met(&self) -> bool {
        (self.over_noise(&self.held_out.identified).iter()).all(|&r| r <= GOAL_OVER_NOISE)
    }
}

fn read(name: &str) -> Result<String, String> {
    let path = format!("{DATA}/{name}");
    std::fs::read_to_string(&path).map_err(|e| format!("cannot read {path}: {e}"))
}

fn numbers(value: &serde_json::Value, what: &str) -> Result<Vec<f64>, String> {
    (value
        .as_array()
        .ok_or(format!("index.json: no {what}"))?
        .iter())
    .map(|v| {
        v.as_f64()
            .ok_or(format!("index.json: {what} is not numbers"))
    })
    .collect()
}

/// The simulated robot: the file's kinematics, `index.json`'s links and drives.
fn simulated(file: &Robot, entry: &serde_json::Value) -> Result<Robot, String> {
    let links = entry["simulated_robot"]
        .as_array()
        .ok_or("index.json: no simulated_robot")?;
    let drives = entry["drives"].as_array().ok_or("index.json: no drives")?;
    if links.len() != file.dof() || drives.len() != file.dof() {
        return Err("index.json: a link and a drive per joint are needed".into());
    }
    let mut robot = file.clone();
    for ((joint, link), drive) in robot.joints.iter_mut().zip(links).zip(drives) {
        let com = numbers(&link["com"], "com")?;
        let rows = (link["inertia"]
            .as_array()
            .ok_or("index.json: no inertia")?
            .iter())
        .map(|r| numbers(r, "inertia"))
        .collect::<Result<Vec<_>, _>>()?;
        if com.len() != 3 || rows.len() != 3 || rows.iter().any(|r| r.len() != 3) {
            return Err("index.json: com is 3 numbers, inertia 3 x 3".into());
        }
        joint.link.mass = link["mass"].as_f64().ok_or("index.json: no mass")?;
        joint.link.com = Vector3::new(com[0], com[1], com[2]);
        joint.link.inertia = Inertia::from_matrix(&Matrix3::from_fn(|r, c| rows[r][c]));
        let term = |key: &str| drive[key].as_f64().ok_or(format!("index.json: no {key}"));
        joint.drive = Drive {
            armature: term("armature")?,
            friction: Friction {
                viscous: term("viscous")?,
                coulomb: term("coulomb")?,
                offset: term("offset")?,
                smoothing: term("smoothing")?,
            },
        };
    }
    Ok(robot)
}

/// The columns `prefix1..prefixN` of a log's text, row by row: the truth the simulation wrote
/// beside the log, which the log reader ignores.
fn columns(text: &str, prefix: &str, n: usize) -> Result<Vec<Vec<f64>>, String> {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().ok_or("an empty log")?.split(',').collect();
    let at: Vec<usize> = (1..=n)
        .map(|i| {
            let name = format!("{prefix}{i}");
            header
                .iter()
                .position(|h| *h == name)
                .ok_or(format!("the held-out log has no {name}"))
        })
        .collect::<Result<_, _>>()?;
    lines
        .map(|line| {
            let values: Vec<&str> = line.split(',').collect();
            at.iter()
                .map(|&k| {
                    (values.get(k).and_then(|v| v.parse().ok()))
                        .ok_or(format!("`{line}`: no number in column {}", k + 1))
                })
                .collect()
        })
        .collect()
}

/// RMS per joint of `tau - predicted` of the robot's own links and drives.
fn own_rms(robot: &Robot, states: &[[&[f64]; 3]], tau: &[Vec<f64>]) -> Vec<f64> {
    let chain = Chain::new(robot);
    let mut squares = vec![0.0; robot.dof()];
    for ([q, qd, qdd], tau) in states.iter().zip(tau) {
        let links = reference(&chain, q, qd, qdd).joint_torques;
        for (i, joint) in robot.joints.iter().enumerate() {
            let e = tau[i] - links[i] - drive_torque(&joint.drive, &qd[i], &qdd[i]);
            squares[i] += e * e;
        }
    }
    let rows = states.len().max(1) as f64;
    squares.iter().map(|s| (s / rows).sqrt()).collect()
}

fn samples<'a>(
    states: &'a [[&'a [f64]; 3]],
    tau: &'a [Vec<f64>],
) -> impl Iterator<Item = TorqueSample<'a>> + 'a {
    states
        .iter()
        .zip(tau)
        .map(|([q, qd, qdd], tau)| TorqueSample { q, qd, qdd, tau })
}

fn logged_state(log: &Log) -> Vec<[&[f64]; 3]> {
    (0..log.t.len())
        .map(|k| [&log.q[k][..], &log.qd[k][..], &log.qdd[k][..]])
        .collect()
}

fn run_robot(
    name: &'static str,
    index: &serde_json::Value,
    cutoff_hz: f64,
) -> Result<RobotCase, String> {
    let entry = &index[name];
    let path = entry["robot_file"]
        .as_str()
        .ok_or("index.json: no robot_file")?;
    let file = Robot::from_path(format!("{}/../{path}", env!("CARGO_MANIFEST_DIR")))
        .map_err(|e| e.to_string())?;
    let n = file.dof();
    let truth = simulated(&file, entry)?;
    let file_of = |part: &str| {
        entry[part]["file"]
            .as_str()
            .ok_or(format!("index.json: no {name}.{part}.file"))
    };
    let made = |part: &str| {
        (entry[part]["repeated_rows"].as_u64())
            .map(|v| v as usize)
            .ok_or(format!("index.json: no {name}.{part}.repeated_rows"))
    };
    let filter = DerivativeFilter { cutoff_hz };
    let training_name = file_of("training")?;
    let training =
        read_log(training_name, &read(training_name)?, n, &filter).map_err(|e| e.to_string())?;
    let fit = identify_torque_log(&file, &training, 0.0, &TorqueOptions::default())?;
    let held_out_name = file_of("held_out")?;
    let text = read(held_out_name)?;
    let held_out = read_log(held_out_name, &text, n, &filter).map_err(|e| e.to_string())?;
    let logged_tau = held_out.tau.as_ref().ok_or("the held-out log has no tau")?;
    let tau_true = columns(&text, "tau_true", n)?;
    let true_state = [
        columns(&text, "q_true", n)?,
        columns(&text, "qd_true", n)?,
        columns(&text, "qdd_true", n)?,
    ];
    let id = &fit.identified;
    let fits = [&id.file, &id.identified, &id.least_squares];
    let logged = logged_state(&held_out);
    let simulated_state: Vec<[&[f64]; 3]> = (0..tau_true.len())
        .map(|k| {
            [
                &true_state[0][k][..],
                &true_state[1][k][..],
                &true_state[2][k][..],
            ]
        })
        .collect();
    let rms = |states: &[[&[f64]; 3]], tau: &[Vec<f64>]| {
        torque_prediction_rms(&file, samples(states, tau), &fits).map(Models::from)
    };
    Ok(RobotCase {
        name,
        cutoff_hz,
        training_notes: training.notes(),
        held_out_notes: held_out.notes(),
        held_out_rows: held_out.t.len(),
        repeated_rows_found: [
            training.report.repeated_rows.len(),
            held_out.report.repeated_rows.len(),
        ],
        repeated_rows_made: [made("training")?, made("held_out")?],
        noise: numbers(&entry["torque_noise"], "torque_noise")?,
        held_out: rms(&logged, logged_tau)?,
        against_truth: rms(&logged, &tau_true)?,
        at_true_state: rms(&simulated_state, &tau_true)?,
        true_parameters: own_rms(&truth, &logged, logged_tau),
        true_parameters_against_truth: own_rms(&truth, &logged, &tau_true),
        true_drives: truth.joints.iter().map(|j| j.drive).collect(),
        fit,
    })
}

/// Both robots' identifications, at each of [`CUTOFFS`].
pub struct DriveIdentificationStudy {
    /// Robot by robot, a case per cut-off.
    pub cases: Vec<RobotCase>,
}

fn drive_json(drives: impl Iterator<Item = Drive>) -> serde_json::Value {
    serde_json::Value::Array(
        drives
            .map(|d| {
                serde_json::json!({
                    "armature": d.armature,
                    "viscous": d.friction.viscous,
                    "coulomb": d.friction.coulomb,
                    "offset": d.friction.offset,
                    "smoothing": d.friction.smoothing,
                })
            })
            .collect(),
    )
}

impl RobotCase {
    /// The figures of `summary.json` for this case.
    fn json(&self) -> serde_json::Value {
        let id = &self.fit.identified;
        serde_json::json!({
            "cutoff_hz": self.cutoff_hz,
            "training_rows": self.fit.training_rows,
            "held_out_rows": self.held_out_rows,
            "torque_noise": self.noise,
            "noise_found": id.noise,
            "heldout_rms": self.held_out.json(),
            "heldout_rms_over_noise": {
                "file": self.over_noise(&self.held_out.file),
                "identified": self.over_noise(&self.held_out.identified),
                "least_squares": self.over_noise(&self.held_out.least_squares),
                "true_parameters": self.over_noise(&self.true_parameters),
            },
            "heldout_rms_true_parameters": self.true_parameters,
            "heldout_rms_against_truth": self.against_truth.json(),
            "heldout_rms_against_truth_true_parameters": self.true_parameters_against_truth,
            "heldout_rms_at_simulated_state_against_truth": self.at_true_state.json(),
            "goal_met": self.goal_met(),
            "repeated_rows_found_training_held_out": self.repeated_rows_found,
            "repeated_rows_made_training_held_out": self.repeated_rows_made,
            "training_rms": {
                "file": id.rms_before,
                "identified": id.rms_after,
                "least_squares": id.rms_least_squares,
            },
            "drives_identified": drive_json(id.robot.joints.iter().map(|j| j.drive)),
            "drives_true": drive_json(self.true_drives.iter().copied()),
            "combinations": id.parameters.len(),
            "not_excited": (id.parameters.iter())
                .filter(|p| p.standard_deviation().is_none())
                .map(|p| p.formula.clone())
                .collect::<Vec<_>>(),
            "condition_number": id.condition_number,
            "constrained_newton_steps": id.constrained,
            "log_notes": { "training": self.training_notes, "held_out": self.held_out_notes },
        })
    }
}

impl DriveIdentificationStudy {
    pub fn run() -> Result<Self, String> {
        let index: serde_json::Value = serde_json::from_str(&read("index.json")?)
            .map_err(|e| format!("{DATA}/index.json: {e}"))?;
        let mut cases = Vec::new();
        for name in ROBOTS {
            for cutoff in CUTOFFS {
                cases.push(run_robot(name, &index, cutoff).map_err(|e| format!("{name}: {e}"))?);
            }
        }
        Ok(DriveIdentificationStudy { cases })
    }

    /// `robot`'s case at `cutoff_hz`.
    pub fn case(&self, robot: &str, cutoff_hz: f64) -> Option<&RobotCase> {
        (self.cases.iter()).find(|c| c.name == robot && c.cutoff_hz == cutoff_hz)
    }

    /// `summary.json`'s `identification_torques`: per robot the figures at `dh identify`'s
    /// default cut-off, and under `cutoff_<f>hz` at the others.
    pub fn summary(&self) -> serde_json::Value {
        let mut robots = serde_json::Map::new();
        for name in ROBOTS {
            let mut part = serde_json::Map::new();
            for c in self.cases.iter().filter(|c| c.name == name) {
                match c.cutoff_hz == CUTOFFS[0] {
                    true => {
                        if let serde_json::Value::Object(figures) = c.json() {
                            part.extend(figures);
                        }
                    }
                    false => {
                        part.insert(format!("cutoff_{}hz", c.cutoff_hz), c.json());
                    }
                }
            }
            robots.insert(name.to_owned(), serde_json::Value::Object(part));
        }
        robots.insert(
            "conditions".into(),
            serde_json::json!("validation/drive_identification_data.py: MuJoCo, links off the file (masses +-5 %, centres of mass +-20 mm, principal moments +-20 %) and drives the file lacks (the KUKA's motor-side); logs with jittering time stamps (0.7 to 9 ms), repeated rows, rounded q and the robot's own lagging qd; 15 s of excitation trained, 6 s of point-to-point moves held out, read by read_log and fitted by identify_torque_log (dh identify --from torques); heldout_rms against the logged torques at the logged state; true_parameters: the simulated robot's own links and drives at the logged state"),
        );
        robots.insert("goal_over_noise".into(), serde_json::json!(GOAL_OVER_NOISE));
        serde_json::json!({ "identification_torques": robots })
    }

    pub fn report(&self, out: &mut String) {
        outln!(out, "\n== Identification from joint torques, logs as controllers write them (validation/drive_identification)");
        let joints = |v: &[f64]| {
            v.iter()
                .map(|x| format!("{x:9.4}"))
                .collect::<Vec<_>>()
                .join(" ")
        };
        for c in &self.cases {
            let id = &c.fit.identified;
            outln!(
                out,
                "{}, derivative filter {} Hz: {} rows trained, {} held out",
                c.name,
                c.cutoff_hz,
                c.fit.training_rows,
                c.held_out_rows
            );
            if c.cutoff_hz == CUTOFFS[0] {
                for note in &c.training_notes {
                    outln!(out, "  training {note}");
                }
            }
            outln!(
                out,
                "  held-out RMS per joint, N*m (goal: identified <= {GOAL_OVER_NOISE} x noise)"
            );
            outln!(
                out,
                "    noise (simulated)               {}",
                joints(&c.noise)
            );
            outln!(
                out,
                "    noise (found by the fit)        {}",
                joints(&id.noise)
            );
            let rows: [(&str, &[f64]); 4] = [
                ("file's model", &c.held_out.file),
                ("identified", &c.held_out.identified),
                ("least squares", &c.held_out.least_squares),
                ("simulated robot's parameters", &c.true_parameters),
            ];
            for (what, rms) in rows {
                outln!(out, "    {what:<31} {}", joints(rms));
                outln!(
                    out,
                    "      over the noise                {}",
                    joints(&c.over_noise(rms))
                );
            }
            outln!(
                out,
                "    against the noise-free torques: identified {}",
                joints(&c.against_truth.identified)
            );
            outln!(
                out,
                "      least squares                          {}",
                joints(&c.against_truth.least_squares)
            );
            outln!(
                out,
                "      simulated robot's parameters           {}",
                joints(&c.true_parameters_against_truth)
            );
            outln!(
                out,
                "      identified at the simulated state      {}",
                joints(&c.at_true_state.identified)
            );
            outln!(out, "  goal met: {}", c.goal_met());
        }
    }
}
