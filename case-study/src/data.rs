//! The committed recordings the case study reads, and the robot file: all found from the
//! workspace root, whatever the current directory.
//!
//! - `validation/case_study/`: the MuJoCo simulation of the article's trajectory
//!   (`kuka_simulation.csv`, every logged step's joint state and sensor wrench) and its joint
//!   positions at 1 kHz (`kuka_encoder_1khz.csv`);
//! - `validation/collision/`, `validation/collision/mismatch/`, `validation/collision/drives/`
//!   and `validation/identification/`: simulated contacts and excitations
//!   (`validation/collision_data.py`, `validation/identification_data.py`), as `.f32z` tables
//!   (compressed float32 rows, [`crate::f32z`]) indexed by `index.json`;
//! - `validation/collision/carrying/`: loads carried ([`carrying`]).

pub mod carrying;

use crate::N;
use dh_dynamics::Wrench;
use nalgebra::{Matrix3, Vector3};

/// The recorded simulation of the article's trajectory.
pub const CASE_STUDY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../validation/case_study");
/// The simulated contacts with the exact model.
pub const COLLISION: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../validation/collision");
/// The simulated contacts of a robot that differs from its file (2 % mass, 10 mm COM).
pub const COLLISION_MISMATCH: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../validation/collision/mismatch"
);
/// The robot file the case study's robot is compiled from.
pub const ROBOT_FILE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../robots/kuka_kr1000.yaml");

/// One logged instant of the simulation.
pub struct Sample {
    pub t: f64,
    pub q: [f64; N],
    pub qd: [f64; N],
    pub qdd: [f64; N],
    pub sensor: Wrench,
}

fn read_csv(name: &str) -> Result<(Vec<String>, Vec<Vec<f64>>), String> {
    let path = format!("{CASE_STUDY}/{name}");
    let text = std::fs::read_to_string(&path).map_err(|e| format!("cannot read {path}: {e}"))?;
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .ok_or(format!("{path}: empty"))?
        .split(',')
        .map(str::to_owned)
        .collect();
    let mut rows = Vec::new();
    for (i, line) in lines.enumerate() {
        let row: Result<Vec<f64>, _> = line.split(',').map(str::parse).collect();
        let row = row.map_err(|e| format!("{path}:{}: {e}", i + 2))?;
        if row.len() != header.len() {
            return Err(format!(
                "{path}:{}: {} values for {} columns",
                i + 2,
                row.len(),
                header.len()
            ));
        }
        rows.push(row);
    }
    Ok((header, rows))
}

/// The simulation's logged steps.
pub fn load_simulation() -> Result<Vec<Sample>, String> {
    let (header, rows) = read_csv("kuka_simulation.csv")?;
    if header.len() != 1 + 3 * N + 6 {
        return Err(format!(
            "kuka_simulation.csv: expected {} columns, found {}",
            1 + 3 * N + 6,
            header.len()
        ));
    }
    let take = |row: &[f64], at: usize| -> [f64; N] { std::array::from_fn(|i| row[at + i]) };
    Ok(rows
        .iter()
        .map(|r| Sample {
            t: r[0],
            q: take(r, 1),
            qd: take(r, 1 + N),
            qdd: take(r, 1 + 2 * N),
            sensor: Wrench::from_array(std::array::from_fn(|i| r[1 + 3 * N + i])),
        })
        .collect())
}

/// Joint positions sampled at 1 kHz, as encoders give them: the sampling interval and the
/// positions.
pub fn load_encoder() -> Result<(f64, Vec<[f64; N]>), String> {
    let (_, rows) = read_csv("kuka_encoder_1khz.csv")?;
    if rows.len() < 4 {
        return Err("kuka_encoder_1khz.csv: too few samples".into());
    }
    let dt = rows[1][0] - rows[0][0];
    Ok((
        dt,
        rows.iter()
            .map(|r| std::array::from_fn(|i| r[1 + i]))
            .collect(),
    ))
}

/// The robot file's model, for the evaluation's ground truth and the identification's prior.
pub fn kuka_model() -> Result<dh_dynamics::Robot, String> {
    let text = std::fs::read_to_string(ROBOT_FILE).map_err(|e| format!("{ROBOT_FILE}: {e}"))?;
    dh_dynamics::Robot::parse("robots/kuka_kr1000.yaml", &text).map_err(|e| e.to_string())
}

/// One simulated instant of a collision dataset: the clean (noise-free) joint state and base
/// wrench.
#[derive(Clone, Debug)]
pub struct Row {
    pub t: f64,
    /// To float32's precision, or to 1e-14 rad where the dataset has `q1_fine..q6_fine`.
    pub q: [f64; N],
    pub qd: [f64; N],
    pub qdd: [f64; N],
    pub wrench: Wrench,
    /// The sensor's mean over the step ending at this instant (`fx_mean..tz_mean`: what a
    /// sensor that averages over its sample period reads), where the dataset has it.
    pub mean_wrench: Option<Wrench>,
    /// In the drives dataset (`collision_data.py --drives`): the joint velocity and the drive
    /// torque applied from this instant over the next step.
    pub drive: Option<Drive>,
}

/// What the drives' side of a row holds (clean, before the measurement model).
#[derive(Clone, Copy, Debug)]
pub struct Drive {
    pub qd: [f64; N],
    pub tau: [f64; N],
}

/// Where a dataset's columns are, from the names index.json gives
/// (`validation/collision_data.py`'s COLUMNS, then the drives' side or carrying's share).
#[derive(Clone, Debug)]
pub(crate) struct Layout {
    count: usize,
    t: usize,
    q: usize,
    qd: usize,
    qdd: usize,
    wrench: usize,
    mean_wrench: Option<usize>,
    /// `qd1` and `tau1`.
    drive: Option<(usize, usize)>,
    /// `q1_fine`: what float32 rounded off `q` (the drives dataset: motor encoders resolve
    /// finer than float32 stores a position).
    q_fine: Option<usize>,
}

impl Layout {
    /// The layout of `index["columns"]`; `what` names the dataset in errors.
    pub(crate) fn of(index: &serde_json::Value, what: &str) -> Result<Self, String> {
        let names: Vec<&str> = index["columns"]
            .as_array()
            .ok_or(format!("{what}/index.json: no columns"))?
            .iter()
            .map(|v| v.as_str().unwrap_or(""))
            .collect();
        let find = |name: &str| names.iter().position(|&n| n == name);
        let need = |name: &str| find(name).ok_or(format!("{what}/index.json: no column {name}"));
        let drive = match (find("qd1"), find("tau1")) {
            (Some(qd), Some(tau)) => Some((qd, tau)),
            _ => None,
        };
        let layout = Layout {
            count: names.len(),
            t: need("t")?,
            q: need("q1")?,
            qd: need("qd_cmd1")?,
            qdd: need("qdd_ff1")?,
            wrench: need("fx")?,
            mean_wrench: find("fx_mean"),
            drive,
            q_fine: find("q1_fine"),
        };
        let groups = [layout.q, layout.qd, layout.qdd]
            .into_iter()
            .map(|at| (at, N))
            .chain([(layout.wrench, 6)])
            .chain(layout.mean_wrench.map(|at| (at, 6)))
            .chain(layout.drive.into_iter().flat_map(|(a, b)| [(a, N), (b, N)]))
            .chain(layout.q_fine.map(|at| (at, N)));
        for (at, width) in groups {
            if at + width > layout.count {
                return Err(format!(
                    "{what}/index.json: a group of columns runs past the last"
                ));
            }
        }
        Ok(layout)
    }

    fn row(&self, r: &[f64]) -> Row {
        let group = |at: usize| -> [f64; N] { std::array::from_fn(|i| r[at + i]) };
        let wrench = |at: usize| Wrench::from_array(std::array::from_fn(|i| r[at + i]));
        let fine = self.q_fine.map_or([0.0; N], group);
        let q = group(self.q);
        Row {
            t: r[self.t],
            q: std::array::from_fn(|i| q[i] + fine[i]),
            qd: group(self.qd),
            qdd: group(self.qdd),
            wrench: wrench(self.wrench),
            mean_wrench: self.mean_wrench.map(wrench),
            drive: self.drive.map(|(qd, tau)| Drive {
                qd: group(qd),
                tau: group(tau),
            }),
        }
    }
}

/// Which sensor a study's rows are read by.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sensor {
    /// The wrench at the row's instant under the torque applied from there on (`fx..tz`):
    /// the simulation's convenience, the feed-forward acceleration's instant.
    Ideal,
    /// As a real sensor reads: its mean over each sample period (`fx_mean..tz_mean`), arriving
    /// [`SENSOR_LATENCY`] later. The rest of the row (the state the controller hands over, the
    /// drives' readings) is delayed with it, as an integrator aligns its streams to the
    /// sensor's known latency: each reading is paired with the state at the end of its period.
    Real,
}

/// The real sensor's latency (its filter's and the transfer's), s: one sample.
pub const SENSOR_LATENCY: f64 = 1e-3;

impl Sensor {
    pub const BOTH: [Sensor; 2] = [Sensor::Ideal, Sensor::Real];

    /// The name the printed tables use.
    pub fn name(self) -> &'static str {
        match self {
            Sensor::Ideal => "ideal sensor",
            Sensor::Real => "real sensor",
        }
    }

    /// What it reads, in a line.
    pub fn description(self) -> &'static str {
        match self {
            Sensor::Ideal => {
                "the wrench at the sample's instant, under the torque applied from there on"
            }
            Sensor::Real => {
                "its mean over each 1 ms period, 1 ms late; the controller's state delayed to match"
            }
        }
    }
}

impl Row {
    /// The row as `sensor` delivers it: for [`Sensor::Real`], the period mean in place of the
    /// instant's wrench, arriving [`SENSOR_LATENCY`] later.
    pub fn read_by(&self, sensor: Sensor) -> Result<Row, String> {
        match sensor {
            Sensor::Ideal => Ok(self.clone()),
            Sensor::Real => Ok(Row {
                t: self.t + SENSOR_LATENCY,
                wrench: self
                    .mean_wrench
                    .ok_or("the dataset has no fx_mean..tz_mean: regenerate it")?,
                ..self.clone()
            }),
        }
    }
}

/// The simulated contacts with joint friction and the drives' torques logged.
pub const COLLISION_DRIVES: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../validation/collision/drives"
);

/// One simulated contact.
pub struct Trial {
    pub peak_n: f64,
    pub impact: bool,
    pub onset: f64,
    pub link: usize,
    pub point: Vector3<f64>,
    pub direction: Vector3<f64>,
    pub rows: Vec<Row>,
}

/// A collision dataset: contact-free production cycles, contact trials and, if recorded,
/// an excitation for identification.
pub struct Dataset {
    pub free: Vec<Vec<Row>>,
    pub trials: Vec<Trial>,
    /// Contact-free excitation for identifying the model, if the dataset has it.
    pub identification: Option<Vec<Row>>,
    /// The simulated robot's links, where it differs from the file and the dataset says how
    /// (`validation/identification_data.py`): the evaluation's ground truth.
    pub simulated_links: Option<Vec<SimulatedLink>>,
}

/// A simulated link's inertial parameters, in the robot file's link frame.
#[derive(Clone, Copy, Debug)]
pub struct SimulatedLink {
    pub mass: f64,
    pub com: Vector3<f64>,
    /// About the centre of mass.
    pub inertia: Matrix3<f64>,
}

impl SimulatedLink {
    fn from_json(link: &serde_json::Value) -> Option<Self> {
        let number = |v: &serde_json::Value| v.as_f64();
        let com: Vec<f64> = link["com"].as_array()?.iter().filter_map(number).collect();
        let rows = link["inertia"].as_array()?;
        let inertia: Vec<f64> = rows
            .iter()
            .filter_map(serde_json::Value::as_array)
            .flatten()
            .filter_map(number)
            .collect();
        let mass = link["mass"].as_f64()?;
        (com.len() == 3 && inertia.len() == 9).then(|| SimulatedLink {
            mass,
            com: Vector3::new(com[0], com[1], com[2]),
            inertia: Matrix3::from_row_slice(&inertia),
        })
    }
}

/// The file's robot with the simulated links' inertial parameters, one per joint.
pub fn with_links(
    file: &dh_dynamics::Robot,
    links: &[SimulatedLink],
) -> Result<dh_dynamics::Robot, String> {
    if links.len() != file.joints.len() {
        return Err(format!(
            "{} simulated links for a robot of {} joints",
            links.len(),
            file.joints.len()
        ));
    }
    let mut robot = file.clone();
    for (joint, link) in robot.joints.iter_mut().zip(links) {
        joint.link.mass = link.mass;
        joint.link.com = link.com;
        joint.link.inertia = dh_dynamics::model::Inertia::from_matrix(&link.inertia);
    }
    Ok(robot)
}

/// The rows of one `.f32z` table of a dataset, as `sensor` delivers them.
pub(crate) fn rows_from(
    bytes: &[u8],
    name: &str,
    layout: &Layout,
    sensor: Sensor,
) -> Result<Vec<Row>, String> {
    let table = crate::f32z::decode(bytes, name)?;
    if table.columns != layout.count {
        return Err(format!(
            "{name}: {} columns, index.json says {}",
            table.columns, layout.count
        ));
    }
    let values: Vec<f64> = table.values.iter().map(|&v| f64::from(v)).collect();
    values
        .chunks_exact(layout.count)
        .map(|r| layout.row(r).read_by(sensor))
        .collect::<Result<_, String>>()
        .map_err(|e| format!("{name}: {e}"))
}

/// Reads the collision dataset in `dir` ([`COLLISION`] or [`COLLISION_MISMATCH`]) as `sensor`
/// delivers it.
pub fn load_collision(dir: &str, sensor: Sensor) -> Result<Dataset, String> {
    let read = |name: &str| {
        std::fs::read(format!("{dir}/{name}")).map_err(|e| format!("cannot read {dir}/{name}: {e}"))
    };
    let index: serde_json::Value = serde_json::from_slice(&read("index.json")?)
        .map_err(|e| format!("{dir}/index.json: {e}"))?;
    let columns = Layout::of(&index, dir)?;
    let mut free = Vec::new();
    for cycle in index["free"]
        .as_array()
        .ok_or("index.json: no free cycles")?
    {
        let file = cycle["file"].as_str().ok_or("free cycle without file")?;
        free.push(rows_from(&read(file)?, file, &columns, sensor)?);
    }
    let trials_file = index["trials_file"]
        .as_str()
        .ok_or("index.json: no trials_file")?;
    let all = rows_from(&read(trials_file)?, trials_file, &columns, sensor)?;
    let mut trials = Vec::new();
    let mut at = 0;
    for t in index["trials"].as_array().ok_or("index.json: no trials")? {
        let count = t["rows"].as_u64().ok_or("trial without rows")? as usize;
        let p = t["point_link_frame"]
            .as_array()
            .ok_or("trial without point")?;
        let point: Vec<f64> = p.iter().filter_map(serde_json::Value::as_f64).collect();
        let d = t["direction_link_frame"]
            .as_array()
            .ok_or("trial without direction")?;
        let direction: Vec<f64> = d.iter().filter_map(serde_json::Value::as_f64).collect();
        if point.len() != 3 || direction.len() != 3 {
            return Err("trial point or direction is not 3 numbers".into());
        }
        let rows = all
            .get(at..at + count)
            .ok_or("the trials table is shorter than its index")?;
        at += count;
        trials.push(Trial {
            peak_n: t["peak_n"].as_f64().unwrap_or(0.0),
            impact: t["profile"] == "impact",
            onset: t["onset_s"].as_f64().unwrap_or(0.0),
            link: t["link"].as_u64().unwrap_or(1) as usize,
            point: Vector3::new(point[0], point[1], point[2]),
            direction: Vector3::new(direction[0], direction[1], direction[2]),
            rows: rows.to_vec(),
        });
    }
    let identification = match index["identification"]["file"].as_str() {
        Some(file) => Some(rows_from(&read(file)?, file, &columns, sensor)?),
        None => None,
    };
    let simulated_links = match index["simulated_robot"].as_array() {
        Some(links) => Some(
            links
                .iter()
                .map(SimulatedLink::from_json)
                .collect::<Option<Vec<_>>>()
                .ok_or(format!("{dir}/index.json: a simulated_robot link is not mass, com (3), inertia (3 x 3)"))?,
        ),
        None => None,
    };
    Ok(Dataset {
        free,
        trials,
        identification,
        simulated_links,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(mean: Option<Wrench>) -> Row {
        Row {
            t: 1.0,
            q: [0.1; N],
            qd: [0.2; N],
            qdd: [0.3; N],
            wrench: Wrench::from_array([1.0; 6]),
            mean_wrench: mean,
            drive: None,
        }
    }

    #[test]
    fn the_real_sensor_delivers_the_period_mean_a_latency_later() {
        let mean = Wrench::from_array([2.0, 3.0, 4.0, 5.0, 6.0, 7.0]);
        let real = row(Some(mean)).read_by(Sensor::Real).unwrap();
        assert_eq!(real.wrench, mean);
        assert_eq!(real.t, 1.0 + SENSOR_LATENCY);
        // The controller's state comes with it (aligned to the latency).
        assert_eq!((real.q, real.qd, real.qdd), ([0.1; N], [0.2; N], [0.3; N]));
        let ideal = row(Some(mean)).read_by(Sensor::Ideal).unwrap();
        assert_eq!((ideal.t, ideal.wrench), (1.0, Wrench::from_array([1.0; 6])));
        let missing = row(None).read_by(Sensor::Real).unwrap_err();
        assert!(missing.contains("fx_mean"), "{missing}");
    }

    #[test]
    fn columns_are_found_by_name() {
        let mut names: Vec<String> = ["t", "fx", "fy", "fz", "tx", "ty", "tz"]
            .map(String::from)
            .to_vec();
        for prefix in ["qdd_ff", "qd_cmd", "q"] {
            names.extend((1..=N).map(|i| format!("{prefix}{i}")));
        }
        let index = serde_json::json!({ "columns": names });
        let layout = Layout::of(&index, "test").unwrap();
        let values: Vec<f64> = (0..names.len()).map(|k| k as f64).collect();
        let r = layout.row(&values);
        assert_eq!(r.wrench.to_array(), [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        assert_eq!(r.qdd[0], 7.0);
        assert_eq!(r.q[5], (7 + 3 * N - 1) as f64);
        assert!(r.mean_wrench.is_none() && r.drive.is_none());
        let short = serde_json::json!({ "columns": ["t", "q1"] });
        assert!(Layout::of(&short, "short")
            .unwrap_err()
            .contains("no column qd_cmd1"));
    }
}
