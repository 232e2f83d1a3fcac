//! Collision detection on simulated data (`validation/collision_data.py`: MuJoCo physics of
//! the KUKA with known contacts), under a realistic measurement model applied here from a seed:
//!
//! - sensor: white noise sigma = 5 N and 5 N*m per axis, a 16-bit converter over +-65 kN and
//!   +-100 kN*m (2 N and 3 N*m steps), an offset of up to 50 N / 20 N*m taken out by a tare at
//!   rest, then a linear drift of up to 0.1 N/min and 0.1 N*m/min per axis;
//! - encoders: positions quantised to 2^-20 turn;
//! - velocities and accelerations: what the controller commands (its velocity now and the
//!   acceleration of the torque it holds for the next step); estimating accelerations from
//!   quantised positions at 1 kHz would be far noisier.
//!
//! Each contact trial is replayed with independent noise several times; the contact-free
//! production cycles are replayed back to back with fresh noise and drift until more than a
//! simulated hour has passed (the physics of a cycle repeats, the measurement does not).

use dh_dynamics::model::identification::Identified;
use dh_dynamics::model::kinematics::point_in_sensor_frame;
use dh_dynamics::{fit_contact, locate_contact, CollisionMonitor, MonitorConfig, Wrench};
use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::Robot;
use dh_dynamics::RobotDynamics;

const N: usize = 6;
/// How often the example replays each contact trial with fresh noise.
pub const NOISE_REPEATS: usize = 8;

pub struct Row {
    pub t: f64,
    pub q: [f64; N],
    pub qd: [f64; N],
    pub qdd: [f64; N],
    pub wrench: Wrench,
}

pub struct Trial {
    pub peak_n: f64,
    pub impact: bool,
    pub onset: f64,
    pub link: usize,
    pub point: Vector3<f64>,
    pub direction: Vector3<f64>,
    pub rows: Vec<Row>,
}

pub struct Dataset {
    pub free: Vec<Vec<Row>>,
    pub trials: Vec<Trial>,
    /// Contact-free excitation for identifying the model, if the dataset has it.
    pub identification: Option<Vec<Row>>,
}

fn rows_from(bytes: &[u8], columns: usize) -> Result<Vec<Row>, String> {
    if bytes.len() % (4 * columns) != 0 {
        return Err(format!(
            "{} bytes is not a whole number of {columns}-column rows",
            bytes.len()
        ));
    }
    let values: Vec<f64> = bytes
        .chunks_exact(4)
        .map(|c| f64::from(f32::from_le_bytes([c[0], c[1], c[2], c[3]])))
        .collect();
    Ok(values
        .chunks_exact(columns)
        .map(|r| Row {
            t: r[0],
            q: std::array::from_fn(|i| r[1 + i]),
            qd: std::array::from_fn(|i| r[7 + i]),
            qdd: std::array::from_fn(|i| r[13 + i]),
            wrench: Wrench::from_array(std::array::from_fn(|i| r[19 + i])),
        })
        .collect())
}

pub fn load(dir: &str) -> Result<Dataset, String> {
    let read = |name: &str| {
        std::fs::read(format!("{dir}/{name}")).map_err(|e| format!("cannot read {dir}/{name}: {e}"))
    };
    let index: serde_json::Value = serde_json::from_slice(&read("index.json")?)
        .map_err(|e| format!("{dir}/index.json: {e}"))?;
    let columns = index["columns"].as_array().map_or(0, Vec::len);
    if columns != 26 {
        return Err(format!(
            "{dir}/index.json: expected 26 columns, found {columns}"
        ));
    }
    let mut free = Vec::new();
    for cycle in index["free"]
        .as_array()
        .ok_or("index.json: no free cycles")?
    {
        free.push(rows_from(
            &read(cycle["file"].as_str().ok_or("free cycle without file")?)?,
            columns,
        )?);
    }
    let all = rows_from(&read("trials.f32")?, columns)?;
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
            .ok_or("trials.f32 shorter than its index")?;
        at += count;
        trials.push(Trial {
            peak_n: t["peak_n"].as_f64().unwrap_or(0.0),
            impact: t["profile"] == "impact",
            onset: t["onset_s"].as_f64().unwrap_or(0.0),
            link: t["link"].as_u64().unwrap_or(1) as usize,
            point: Vector3::new(point[0], point[1], point[2]),
            direction: Vector3::new(direction[0], direction[1], direction[2]),
            rows: rows
                .iter()
                .map(|r| Row {
                    t: r.t,
                    q: r.q,
                    qd: r.qd,
                    qdd: r.qdd,
                    wrench: r.wrench,
                })
                .collect(),
        });
    }
    let identification = match index["identification"]["file"].as_str() {
        Some(file) => Some(rows_from(&read(file)?, columns)?),
        None => None,
    };
    Ok(Dataset {
        free,
        trials,
        identification,
    })
}

/// The monitor's settings for the exact model, from the sensor's noise (sigma = 5 N and
/// 5 N*m per sample; about 2.3 after the 2 ms filter): per-axis thresholds of 15 N and 18 N*m
/// (6.5 and 8 sigma), the six axes together at 0.85 of that (the contact shows on several
/// axes, noise does not), 0.1 % of the dynamic wrench for the model's rounding and the
/// servo's small corrections, 2 samples of debounce: no false alarm in three simulated hours
/// at four noise seeds, where every lower setting tried raised some.
pub fn exact_model_config() -> MonitorConfig {
    MonitorConfig {
        force_threshold: 15.0,
        moment_threshold: 18.0,
        dynamic_fraction: 0.001,
        filter_time_constant: 0.002,
        debounce_samples: 2,
        combined_threshold: 0.85,
        impulse_window: 0.15,
        ..MonitorConfig::default()
    }
}

/// Identifies the model from the dataset's contact-free excitation (every `every`-th sample),
/// measured as every other run is (noise, offset, quantisation, encoders). The accelerations stay the controller's (its file model's forward
/// dynamics of its feed-forward): recomputing them with the identified model made the
/// residual far worse (up to 530 N*m), since the base wrench pins down what the base sees of each link,
/// not the joint-space inertia that forward dynamics needs.
pub fn identify(
    data: &Dataset,
    model: &dh_dynamics::Robot,
    seed: u64,
    every: usize,
) -> Result<Identified, String> {
    use dh_dynamics::model::identification::{identify, Prior, Sample};
    let rows = data
        .identification
        .as_ref()
        .ok_or("the dataset has no identification run")?;
    let mut sensor = Measurement::new(seed);
    let measured: Vec<([f64; N], &Row, Wrench)> = rows
        .iter()
        .map(|r| (Measurement::encoder(&r.q), r, sensor.sensor(&r.wrench, r.t)))
        .collect();
    let samples = measured
        .iter()
        .step_by(every.max(1))
        .map(|(q, r, w)| Sample {
            q,
            qd: &r.qd,
            qdd: &r.qdd,
            wrench: *w,
        });
    let prior = Prior {
        sensor_sigma: Measurement::SIGMA[0],
        ..Prior::default()
    };
    identify(model, samples, &prior)
}

/// The settings for the mismatched robot's identified model: the residual left is the
/// controller's own (its feed-forward still uses the file's model, and the servo's correction
/// of that moves the robot off the acceleration it hands over: up to 12 N and 28 N*m on the
/// production cycles), so thresholds of 32 N / 55 N*m and 0.5 % of the dynamic wrench; no
/// false alarm in three simulated hours at three noise seeds.
pub fn identified_model_config() -> MonitorConfig {
    MonitorConfig {
        force_threshold: 32.0,
        moment_threshold: 55.0,
        dynamic_fraction: 0.005,
        ..exact_model_config()
    }
}

/// The sensor and encoders of one run.
struct Measurement {
    rng: ChaCha8Rng,
    offset: [f64; 6],
    drift_per_s: [f64; 6],
}

impl Measurement {
    const STEP: [f64; 6] = [2.0, 2.0, 2.0, 3.0, 3.0, 3.0];
    const SIGMA: [f64; 6] = [5.0; 6];
    const ENCODER_STEP: f64 = std::f64::consts::TAU / 1_048_576.0;

    fn new(seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let offset =
            std::array::from_fn(|k| rng.random_range(-1.0..1.0) * if k < 3 { 50.0 } else { 20.0 });
        let drift_per_s = std::array::from_fn(|_| rng.random_range(-1.0..1.0) * 0.1 / 60.0);
        Measurement {
            rng,
            offset,
            drift_per_s,
        }
    }

    fn gaussian(&mut self) -> f64 {
        // Box-Muller.
        let u1: f64 = self.rng.random_range(f64::MIN_POSITIVE..1.0);
        let u2: f64 = self.rng.random();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }

    /// What the sensor reads at `since_tare` seconds after the tare.
    fn sensor(&mut self, clean: &Wrench, since_tare: f64) -> Wrench {
        let clean = clean.to_array();
        Wrench::from_array(std::array::from_fn(|k| {
            let v = clean[k]
                + self.offset[k]
                + self.drift_per_s[k] * since_tare
                + Self::SIGMA[k] * self.gaussian();
            (v / Self::STEP[k]).round() * Self::STEP[k]
        }))
    }

    fn encoder(q: &[f64; N]) -> [f64; N] {
        q.map(|x| (x / Self::ENCODER_STEP).round() * Self::ENCODER_STEP)
    }
}

fn monitor<R: RobotDynamics<N>>(
    robot: R,
    config: MonitorConfig,
    rest: &[Row],
    sensor: &mut Measurement,
) -> CollisionMonitor<R, N> {
    let mut m = CollisionMonitor::new(robot, config).expect("valid settings");
    let samples: Vec<(Wrench, [f64; N])> = rest
        .iter()
        .map(|r| (sensor.sensor(&r.wrench, 0.0), Measurement::encoder(&r.q)))
        .collect();
    m.tare(samples.iter().map(|(w, q)| (w, q)))
        .expect("finite tare samples");
    m
}

fn percentile(values: &mut [f64], p: f64) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    values.sort_by(f64::total_cmp);
    let k = ((p / 100.0) * (values.len() - 1) as f64).round() as usize;
    Some(values[k])
}

#[derive(Default)]
pub struct ForceRow {
    pub force_n: f64,
    /// Detected, of trials.
    pub ramp: (usize, usize),
    pub impact: (usize, usize),
    /// Localisation errors, mm.
    pub ramp_errors: Vec<f64>,
    pub impact_errors: Vec<f64>,
}

impl ForceRow {
    pub fn localisation_median(&self, impact: bool) -> Option<f64> {
        let mut errors = if impact {
            self.impact_errors.clone()
        } else {
            self.ramp_errors.clone()
        };
        percentile(&mut errors, 50.0)
    }
}

pub struct Results {
    pub by_force: Vec<ForceRow>,
    /// Of the 100 N contacts, the fraction that even an ideal detector could not catch within
    /// 10 ms (see `oracle_snr_at_10ms`).
    pub beyond_10ms_for_any_detector_100n: f64,
    /// Every detected 100 N contact: delay (ms), whether an impact, the link.
    pub delays_100n: Vec<(f64, bool, usize)>,
    pub delay_ms_p95_100n: Option<f64>,
    pub delay_ms_median_100n: Option<f64>,
    pub false_positives: usize,
    pub collision_free_seconds: f64,
    pub trial_false_alarms: usize,
    pub localisation_error_mm_median: Option<f64>,
    pub localisation_error_mm_p90: Option<f64>,
    /// The median with the line of action's first surface (`locate_contact`) instead of the
    /// fit (`fit_contact`), for comparison.
    pub localisation_error_mm_median_line: Option<f64>,
    /// The same for contacts of 100 N and more.
    pub localisation_error_mm_median_100n_up: Option<f64>,
    /// Medians for ramps (quasi-static pushes) and impacts of 100 N and more.
    pub localisation_error_mm_median_ramps: Option<f64>,
    pub localisation_error_mm_median_impacts: Option<f64>,
    pub on_link_fraction: f64,
    /// Detected contacts whose point no pusher could reach (inside or behind another link's
    /// capsule at that pose), left out of the localisation figures.
    pub unreachable_contacts: usize,
    pub localised_contacts: usize,
}

/// The signal-to-noise ratio that an ideal detector would have 10 ms after a contact's onset:
/// one that knows the contact's whole clean compensated wrench in advance (a matched filter)
/// and only has to tell it from the sensor's white noise (sigma per sample and axis). Nothing
/// detects a contact earlier than this allows: with a test at every sample of an hour, zero
/// false alarms need about 5.9 (one-sided, 3.6e6 tests), and catching 95 % of contacts 1.64
/// more, 7.5. A detector that does not know the contact's direction and shape needs more.
pub fn oracle_snr_at_10ms(trial: &Trial, sigma: f64) -> Option<f64> {
    let first = trial.rows.iter().position(|r| r.t >= trial.onset - 1e-9)?;
    let energy: f64 = trial
        .rows
        .get(first..=first + 10)?
        .iter()
        .map(|r| {
            let clean = r.wrench - Robot::base_wrench(&r.q, &r.qd, &r.qdd);
            clean.force.norm_squared() + clean.moment.norm_squared()
        })
        .sum();
    Some(energy.sqrt() / sigma)
}

/// The SNR an ideal detector needs to catch 95 % of contacts with no false alarm in an hour.
pub const ORACLE_SNR_NEEDED: f64 = 7.5;

impl Results {
    /// The 95th-percentile delay of the detected 100 N ramps (`false`) or impacts (`true`), ms.
    pub fn delay_ms_p95_of(&self, impact: bool) -> Option<f64> {
        let mut delays: Vec<f64> = self
            .delays_100n
            .iter()
            .filter(|d| d.1 == impact)
            .map(|d| d.0)
            .collect();
        percentile(&mut delays, 95.0)
    }

    pub fn detection_rate(&self, force: f64) -> Option<f64> {
        self.by_force.iter().find(|r| r.force_n == force).map(|r| {
            let (d, n) = (r.ramp.0 + r.impact.0, r.ramp.1 + r.impact.1);
            d as f64 / n.max(1) as f64
        })
    }
}

/// The true contact point and push direction in {S}.
pub fn true_contact(
    robot: &dh_dynamics::Robot,
    q: &[f64; N],
    trial: &Trial,
) -> (Vector3<f64>, Vector3<f64>) {
    let point = point_in_sensor_frame(robot, q, trial.link, &trial.point);
    let ahead = point_in_sensor_frame(robot, q, trial.link, &(trial.point + trial.direction));
    (point, ahead - point)
}

/// Whether a pusher can reach the contact: the point is not inside another link's capsule and
/// the line it comes in along (4 m of it, sampled every 5 mm) keeps clear of the other links.
fn reachable(q: &[f64; N], link: usize, point: &Vector3<f64>, push: &Vector3<f64>) -> bool {
    let capsules = Robot::capsules(q);
    (0..800).all(|k| {
        let x = point - push * (k as f64 * 0.005);
        capsules
            .iter()
            .enumerate()
            .filter(|(i, _)| i + 1 != link)
            .all(|(_, c)| c.map_or(true, |c| c.signed_distance(&x) > 0.0))
    })
}

/// Runs every trial `repeats` times with fresh noise and the contact-free cycles for
/// `free_seconds`.
pub fn evaluate<R: RobotDynamics<N> + Clone>(
    model: &R,
    data: &Dataset,
    robot: &dh_dynamics::Robot,
    config: MonitorConfig,
    seed: u64,
    repeats: usize,
    free_seconds: f64,
) -> Results {
    let rest = &data.free[0][..200.min(data.free[0].len())];
    let mut forces: Vec<f64> = data.trials.iter().map(|t| t.peak_n).collect();
    forces.sort_by(f64::total_cmp);
    forces.dedup();
    let mut by_force: Vec<ForceRow> = forces
        .iter()
        .map(|&f| ForceRow {
            force_n: f,
            ..Default::default()
        })
        .collect();
    let (mut delays_100, mut errors, mut errors_100) = (Vec::new(), Vec::new(), Vec::new());
    let (mut errors_ramps, mut errors_impacts) = (Vec::new(), Vec::new());
    let mut delays_100n = Vec::new();
    let mut errors_line = Vec::new();
    let (mut on_link, mut located, mut trial_false_alarms, mut unreachable) =
        (0usize, 0usize, 0usize, 0usize);
    for (k, trial) in data.trials.iter().enumerate() {
        for repeat in 0..repeats {
            let mut sensor = Measurement::new(
                seed ^ ((k * repeats + repeat) as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15),
            );
            let mut m = monitor(model.clone(), config, rest, &mut sensor);
            let mut detected = None;
            let mut impulse = None;
            for row in &trial.rows {
                let raw = sensor.sensor(&row.wrench, row.t);
                let q = Measurement::encoder(&row.q);
                let Ok(status) = m.update(row.t, &raw, &q, &row.qd, &row.qdd) else {
                    continue;
                };
                if let Some(event) = status.event {
                    if event.time + 1e-9 < trial.onset {
                        trial_false_alarms += 1;
                    } else if detected.is_none() {
                        detected = Some(event.time - trial.onset);
                    }
                }
                // The first contact's impulse, once it has cleared.
                if detected.is_some() && impulse.is_none() && !status.in_contact {
                    impulse = m.contact_impulse();
                }
            }
            let row = by_force
                .iter_mut()
                .find(|r| r.force_n == trial.peak_n)
                .expect("force listed");
            let cell = if trial.impact {
                &mut row.impact
            } else {
                &mut row.ramp
            };
            cell.1 += 1;
            let Some(delay) = detected else {
                continue;
            };
            cell.0 += 1;
            if trial.peak_n == 100.0 {
                delays_100n.push((delay * 1e3, trial.impact, trial.link));
                delays_100.push(delay * 1e3);
            }
            // Localise with the contact's impulse wrench (see `ContactImpulse`): until the
            // end of the trial if the contact has not cleared by then.
            let Some(contact) = impulse.or_else(|| m.contact_impulse()) else {
                continue;
            };
            let (truth, push) = true_contact(robot, &contact.pose, trial);
            if !reachable(&contact.pose, trial.link, &truth, &push) {
                unreachable += 1;
            } else if let Some(estimate) =
                fit_contact(&contact.impulse, &Robot::capsules(&contact.pose), 0.0)
            {
                located += 1;
                on_link += usize::from(estimate.link + 1 == trial.link);
                let error = (estimate.point - truth).norm() * 1e3;
                if trial.impact {
                    &mut row.impact_errors
                } else {
                    &mut row.ramp_errors
                }
                .push(error);
                if let Some(line) =
                    locate_contact(&contact.impulse, &Robot::capsules(&contact.pose), 0.0)
                {
                    errors_line.push((line.point - truth).norm() * 1e3);
                }
                errors.push(error);
                if trial.peak_n >= 100.0 {
                    errors_100.push(error);
                    if trial.impact {
                        &mut errors_impacts
                    } else {
                        &mut errors_ramps
                    }
                    .push(error);
                }
            }
        }
    }
    // A simulated hour and more without contact: the production cycles back to back.
    let mut sensor = Measurement::new(seed ^ 0xf00d);
    let mut m = monitor(model.clone(), config, rest, &mut sensor);
    let (mut t, mut false_positives) = (0.0, 0usize);
    let dt = 1e-3;
    'hour: loop {
        for cycle in &data.free {
            for row in cycle {
                t += dt;
                let raw = sensor.sensor(&row.wrench, t);
                let q = Measurement::encoder(&row.q);
                if let Ok(status) = m.update(t, &raw, &q, &row.qd, &row.qdd) {
                    false_positives += usize::from(status.event.is_some());
                }
            }
            if t >= free_seconds {
                break 'hour;
            }
        }
    }
    let mut delays_all = delays_100.clone();
    let hundred: Vec<f64> = data
        .trials
        .iter()
        .filter(|t| t.peak_n == 100.0)
        .filter_map(|t| oracle_snr_at_10ms(t, Measurement::SIGMA[0]))
        .collect();
    let weak = hundred
        .iter()
        .filter(|&&snr| snr < ORACLE_SNR_NEEDED)
        .count();
    Results {
        beyond_10ms_for_any_detector_100n: weak as f64 / hundred.len().max(1) as f64,
        by_force,
        delays_100n,
        delay_ms_p95_100n: percentile(&mut delays_100, 95.0),
        delay_ms_median_100n: percentile(&mut delays_all, 50.0),
        false_positives,
        collision_free_seconds: t,
        trial_false_alarms,
        localisation_error_mm_median: percentile(&mut errors.clone(), 50.0),
        localisation_error_mm_p90: percentile(&mut errors, 90.0),
        localisation_error_mm_median_line: percentile(&mut errors_line, 50.0),
        localisation_error_mm_median_100n_up: percentile(&mut errors_100, 50.0),
        localisation_error_mm_median_ramps: percentile(&mut errors_ramps, 50.0),
        localisation_error_mm_median_impacts: percentile(&mut errors_impacts, 50.0),
        on_link_fraction: on_link as f64 / located.max(1) as f64,
        unreachable_contacts: unreachable,
        localised_contacts: located,
    }
}
