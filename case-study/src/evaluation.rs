//! The case study's evaluations: the compensation's errors against the simulated sensor (the
//! article's Table 2), and collision detection on simulated contacts
//! (`validation/collision_data.py`: MuJoCo physics of the KUKA with known contacts) under the
//! seeded measurement model of [`crate::measurement`], with the exact model, with a mismatched
//! one, and with the model identified from the mismatched robot.
//!
//! Each contact trial is replayed with independent noise several times; the contact-free
//! production cycles are replayed back to back with fresh noise and drift until more than a
//! simulated hour has passed (the physics of a cycle repeats, the measurement does not).

use crate::batch::{base_wrenches, State};
use crate::data::{Dataset, Row, Sample, Trial};
use crate::measurement::{estimate, Measurement};
use crate::{Robot, N};
use dh_dynamics::model::kinematics::point_in_sensor_frame;
use dh_dynamics::{
    fit_contact, locate_contact, CollisionMonitor, MonitorConfig, RobotDynamics, RuntimeRobot,
    Wrench,
};
use dh_identification::Identified;
use nalgebra::Vector3;

/// How often the case study replays each contact trial with fresh noise.
pub const NOISE_REPEATS: usize = 8;
/// The collision-free run lasts a simulated hour.
pub const HOUR: f64 = 3600.0;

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
    use dh_identification::{identify, Prior, Sample};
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

/// A monitor of `robot` tared on the `rest` samples as `sensor` reads them.
pub(crate) fn monitor<R: RobotDynamics<N>>(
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

/// The seed of noise draw `repeat` of trial `k`: distinct for every pair, spread over the bits.
pub fn trial_seed(seed: u64, k: usize, repeats: usize, repeat: usize) -> u64 {
    seed ^ ((k * repeats + repeat) as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15)
}

pub fn percentile(values: &mut [f64], p: f64) -> Option<f64> {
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
    /// Of the contact-free run, the time with a contact raised: a residual that stays above
    /// its threshold is one long false alarm, one that hovers near it many short ones.
    pub seconds_in_alarm: f64,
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
pub fn reachable(q: &[f64; N], link: usize, point: &Vector3<f64>, push: &Vector3<f64>) -> bool {
    let capsules = Robot::capsules(q);
    (0..800).all(|k| {
        let x = point - push * (k as f64 * 0.005);
        capsules
            .iter()
            .enumerate()
            .filter(|(i, _)| i + 1 != link)
            .all(|(_, c)| c.is_none_or(|c| c.signed_distance(&x) > 0.0))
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
            let mut sensor = Measurement::new(trial_seed(seed, k, repeats, repeat));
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
    let (mut t, mut false_positives, mut seconds_in_alarm) = (0.0, 0usize, 0.0);
    let dt = 1e-3;
    'hour: loop {
        for cycle in &data.free {
            for row in cycle {
                t += dt;
                let raw = sensor.sensor(&row.wrench, t);
                let q = Measurement::encoder(&row.q);
                if let Ok(status) = m.update(t, &raw, &q, &row.qd, &row.qdd) {
                    false_positives += usize::from(status.event.is_some());
                    if status.in_contact {
                        seconds_in_alarm += dt;
                    }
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
        seconds_in_alarm,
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

/// max_t |theory - simulation| / max_t |simulation| * 100, per axis.
pub fn table2(theory: &[Wrench], simulation: &[Wrench]) -> [f64; 6] {
    std::array::from_fn(|axis| {
        let worst = theory
            .iter()
            .zip(simulation)
            .map(|(a, b)| (a.to_array()[axis] - b.to_array()[axis]).abs())
            .fold(0.0, f64::max);
        let peak = simulation
            .iter()
            .map(|b| b.to_array()[axis].abs())
            .fold(0.0, f64::max);
        100.0 * worst / peak.max(f64::MIN_POSITIVE)
    })
}

/// max_t |simulation - theory|, per axis: the compensated reading's largest excursion.
pub fn residual_max(theory: &[Wrench], simulation: &[Wrench]) -> [f64; 6] {
    std::array::from_fn(|axis| {
        theory
            .iter()
            .zip(simulation)
            .map(|(a, b)| (b.to_array()[axis] - a.to_array()[axis]).abs())
            .fold(0.0, f64::max)
    })
}

/// The compensation on the recorded trajectory: theory against the simulated sensor, for the
/// simulator's exact joint state and for a state estimated from the encoder positions alone.
pub struct Compensation {
    pub samples: Vec<Sample>,
    /// The simulated sensor at each logged step.
    pub simulation: Vec<Wrench>,
    /// The compensation from the simulator's exact joint state.
    pub exact: Vec<Wrench>,
    /// The compensation from 1 kHz encoder positions ([`estimate`]).
    pub estimated: Vec<Wrench>,
    /// [`table2`] for each.
    pub exact_errors: [f64; 6],
    pub estimated_errors: [f64; 6],
    /// [`residual_max`] for each.
    pub residual: [f64; 6],
    pub residual_estimated: [f64; 6],
}

impl Compensation {
    /// Compares the compensation with the simulation's `samples`, the estimated state from
    /// the encoder `positions` sampled every `dt`.
    pub fn new(samples: Vec<Sample>, dt: f64, positions: &[[f64; N]]) -> Result<Self, String> {
        let simulation: Vec<Wrench> = samples.iter().map(|s| s.sensor).collect();
        let exact_states: Vec<State> = samples.iter().map(|s| (s.q, s.qd, s.qdd)).collect();
        let estimated_states: Vec<State> = samples
            .iter()
            .map(|s| {
                let k = (s.t / dt).round() as usize;
                let (qd, qdd) = estimate(positions, k, dt)
                    .ok_or(format!("no encoder history at t = {}", s.t))?;
                Ok((positions[k], qd, qdd))
            })
            .collect::<Result<_, String>>()?;
        let (exact, estimated) = (
            base_wrenches(&exact_states),
            base_wrenches(&estimated_states),
        );
        Ok(Compensation {
            exact_errors: table2(&exact, &simulation),
            estimated_errors: table2(&estimated, &simulation),
            residual: residual_max(&exact, &simulation),
            residual_estimated: residual_max(&estimated, &simulation),
            samples,
            simulation,
            exact,
            estimated,
        })
    }
}

/// Collision detection on the simulated contacts: with the exact model, with a mismatched
/// one (as it is, and with thresholds raised until it stops raising false alarms), and with
/// the model identified from the mismatched robot.
pub struct CollisionStudy {
    /// The exact model's settings ([`exact_model_config`]), also used for the mismatch.
    pub config: MonitorConfig,
    pub exact_model: Results,
    pub mismatch: Results,
    /// The raised thresholds for the mismatch.
    pub raised: MonitorConfig,
    pub mismatch_raised: Results,
    /// The model identified from the mismatched robot's contact-free excitation.
    pub identified: Identified,
    /// Its settings ([`identified_model_config`]).
    pub identified_config: MonitorConfig,
    pub mismatch_identified: Results,
}

impl CollisionStudy {
    /// Runs every evaluation on the datasets in [`crate::data`], each trial replayed
    /// [`NOISE_REPEATS`] times and the contact-free cycles for [`HOUR`].
    pub fn run() -> Result<Self, String> {
        let model = crate::data::kuka_model()?;
        let config = exact_model_config();
        let exact_model = evaluate(
            &Robot,
            &crate::data::load_collision(crate::data::COLLISION)?,
            &model,
            config,
            2026,
            NOISE_REPEATS,
            HOUR,
        );
        let mismatch_data = crate::data::load_collision(crate::data::COLLISION_MISMATCH)?;
        let mismatch = evaluate(
            &Robot,
            &mismatch_data,
            &model,
            config,
            2027,
            NOISE_REPEATS,
            HOUR,
        );
        // What mismatch costs: thresholds raised until it stops raising false alarms.
        let raised = MonitorConfig {
            force_threshold: 250.0,
            moment_threshold: 800.0,
            dynamic_fraction: 0.03,
            combined_threshold: 0.0,
            ..config
        };
        let mismatch_raised = evaluate(
            &Robot,
            &mismatch_data,
            &model,
            raised,
            2028,
            NOISE_REPEATS,
            HOUR,
        );
        // What identification buys back: the model identified from 20 s of contact-free
        // excitation of the mismatched robot, then the exact model's settings.
        let identified = identify(&mismatch_data, &model, 2029, 1)?;
        let identified_config = identified_model_config();
        let identified_kuka =
            RuntimeRobot::<N>::new(identified.robot.clone()).map_err(|e| e.to_string())?;
        let mismatch_identified = evaluate(
            &identified_kuka,
            &mismatch_data,
            &model,
            identified_config,
            2030,
            NOISE_REPEATS,
            HOUR,
        );
        Ok(CollisionStudy {
            config,
            exact_model,
            mismatch,
            raised,
            mismatch_raised,
            identified,
            identified_config,
            mismatch_identified,
        })
    }
}
