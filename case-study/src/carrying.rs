//! Carrying loads: the KUKA picks and places loads of 100 to 1000 kg with centres of mass up to
//! 300 mm off the flange (`validation/carrying_data.py`: MuJoCo physics, the load's inertia
//! ramping in over 0.3 s at each grasp and out at each release, the controller's feed-forward
//! with the load as entered, a few per cent and up to 20 mm off the truth), replayed under the
//! seeded measurement model of [`crate::measurement`].
//!
//! The controller announces each grasp (with the load as entered) and each release to the
//! monitor, which estimates and adopts the payload ([`dh_dynamics::PayloadChangeConfig`]).
//! Figures: how far each adopted payload is from the truth and how long it took; whether
//! contacts while carrying are raised; false alarms over an hour of cycles back to back, each
//! cycle with its own load.

use crate::data::{rows_from, Row};
use crate::evaluation::{exact_model_config, percentile, trial_seed};
use crate::measurement::Measurement;
use crate::{Robot, N};
use dh_dynamics::{CollisionMonitor, MonitorConfig, Payload, Wrench};

/// How often each contact trial while carrying is replayed with fresh noise.
pub const CARRYING_REPEATS: usize = 4;

/// Loads from this mass on count as the rated load (the goal's "carrying 1000 kg"), kg.
pub const HEAVY_KG: f64 = 900.0;

/// Where the data is.
pub const CARRYING: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../validation/collision/carrying"
);

/// A load as simulated and as the controller knows it.
pub struct Load {
    pub truth: Payload,
    pub nominal: Payload,
}

/// A grasp (`true`) or a release at a time of its segment, s.
pub struct Event {
    pub t: f64,
    pub grasp: bool,
}

/// One simulated run from rest at the pick pose: its rows, load and events.
pub struct Segment {
    pub rows: Vec<Row>,
    pub load: Load,
    pub events: Vec<Event>,
}

/// A contact while carrying.
pub struct CarryingTrial {
    pub segment: Segment,
    pub peak_n: f64,
    pub impact: bool,
    pub onset: f64,
}

pub struct CarryingData {
    pub cycles: Vec<Segment>,
    pub trials: Vec<CarryingTrial>,
}

fn payload_of(value: &serde_json::Value, what: &str) -> Result<Payload, String> {
    let numbers = |key: &str, n: usize| -> Result<Vec<f64>, String> {
        let v: Vec<f64> = match &value[key] {
            serde_json::Value::Array(a) => a.iter().filter_map(serde_json::Value::as_f64).collect(),
            other => other.as_f64().into_iter().collect(),
        };
        match v.len() == n {
            true => Ok(v),
            false => Err(format!("{what}: `{key}` is not {n} numbers")),
        }
    };
    let (m, c, i) = (
        numbers("mass", 1)?,
        numbers("com", 3)?,
        numbers("inertia", 6)?,
    );
    Payload::new(
        m[0],
        [c[0], c[1], c[2]],
        [i[0], i[1], i[2], i[3], i[4], i[5]],
    )
    .map_err(|e| format!("{what}: {e}"))
}

fn segment(entry: &serde_json::Value, rows: &[Row], what: &str) -> Result<Segment, String> {
    let load = Load {
        truth: payload_of(&entry["load"]["true"], &format!("{what} true load"))?,
        nominal: payload_of(&entry["load"]["nominal"], &format!("{what} nominal load"))?,
    };
    let events = entry["events"]
        .as_array()
        .ok_or(format!("{what}: no events"))?
        .iter()
        .map(|e| {
            Ok(Event {
                t: e["t"].as_f64().ok_or(format!("{what}: event without t"))?,
                grasp: match e["kind"].as_str() {
                    Some("grasp") => true,
                    Some("release") => false,
                    _ => return Err(format!("{what}: event kind is neither grasp nor release")),
                },
            })
        })
        .collect::<Result<Vec<_>, String>>()?;
    Ok(Segment {
        rows: rows.to_vec(),
        load,
        events,
    })
}

/// Reads the carrying dataset in `dir` ([`CARRYING`]).
pub fn load_carrying(dir: &str) -> Result<CarryingData, String> {
    let read = |name: &str| {
        std::fs::read(format!("{dir}/{name}")).map_err(|e| format!("cannot read {dir}/{name}: {e}"))
    };
    let index: serde_json::Value = serde_json::from_slice(&read("index.json")?)
        .map_err(|e| format!("{dir}/index.json: {e}"))?;
    let columns = index["columns"].as_array().map_or(0, Vec::len);
    if columns < 26 {
        return Err(format!(
            "{dir}/index.json: {columns} columns, expected 26 or more"
        ));
    }
    let mut parts = Vec::new();
    for (list, default_file) in [("cycles", "cycles.f32z"), ("trials", "trials.f32z")] {
        let file = index[format!("{list}_file")]
            .as_str()
            .unwrap_or(default_file);
        let all = rows_from(&read(file)?, file, columns)?;
        let mut at = 0;
        let mut segments = Vec::new();
        for (k, entry) in index[list]
            .as_array()
            .ok_or(format!("index.json: no {list}"))?
            .iter()
            .enumerate()
        {
            let count = entry["rows"]
                .as_u64()
                .ok_or(format!("{list}[{k}] without rows"))? as usize;
            let rows = all
                .get(at..at + count)
                .ok_or(format!("{file} is shorter than its index"))?;
            at += count;
            segments.push((
                segment(entry, rows, &format!("{list}[{k}]"))?,
                entry.clone(),
            ));
        }
        parts.push(segments);
    }
    let trials = parts
        .pop()
        .unwrap_or_default()
        .into_iter()
        .map(|(segment, entry)| CarryingTrial {
            segment,
            peak_n: entry["peak_n"].as_f64().unwrap_or(0.0),
            impact: entry["profile"] == "impact",
            onset: entry["onset_s"].as_f64().unwrap_or(0.0),
        })
        .collect();
    let cycles = parts
        .pop()
        .unwrap_or_default()
        .into_iter()
        .map(|(segment, _)| segment)
        .collect();
    Ok(CarryingData { cycles, trials })
}

/// What the evaluation found.
#[derive(Default)]
pub struct CarryingResults {
    /// Per adopted grasp estimate: mass error (% of the true mass), centre-of-mass error (mm),
    /// seconds from the announcement to the adoption.
    pub mass_error_pct: Vec<f64>,
    pub com_error_mm: Vec<f64>,
    pub seconds_to_estimate: Vec<f64>,
    /// The nominal (entered) loads' errors, for comparison.
    pub nominal_mass_error_pct: Vec<f64>,
    pub nominal_com_error_mm: Vec<f64>,
    /// Per adopted release estimate: the mass left, kg.
    pub release_mass_kg: Vec<f64>,
    /// Grasps whose estimate was never adopted.
    pub grasps_not_adopted: usize,
    /// Contacts while carrying, by peak force: detected, trials.
    pub by_force: Vec<(f64, usize, usize)>,
    /// Delays of the detected 200 N contacts, ms.
    pub delays_ms_200n: Vec<f64>,
    /// 200 N contacts while carrying 900 kg or more: detected, trials.
    pub heavy_200n: (usize, usize),
    pub false_alarms_before_onset_in_trials: usize,
    pub false_positives: usize,
    pub collision_free_seconds: f64,
}

impl CarryingResults {
    pub fn detection_rate(&self, force: f64) -> Option<f64> {
        self.by_force
            .iter()
            .find(|f| f.0 == force)
            .map(|f| f.1 as f64 / f.2.max(1) as f64)
    }

    pub fn p95(values: &[f64]) -> Option<f64> {
        percentile(&mut values.to_vec(), 95.0)
    }
}

/// Replays one segment from time `offset` on `monitor`, announcing its events. Calls
/// `on_event` for every contact raised, with the segment's own time.
fn replay(
    monitor: &mut CollisionMonitor<Robot, N>,
    sensor: &mut Measurement,
    segment: &Segment,
    offset: f64,
    results: &mut CarryingResults,
    mut on_event: impl FnMut(f64),
) -> f64 {
    let mut next = 0;
    let mut pending: Option<(f64, bool)> = None;
    let mut t = offset;
    for row in &segment.rows {
        t = offset + row.t;
        while let Some(event) = segment.events.get(next).filter(|e| e.t <= row.t + 1e-9) {
            let prior = match event.grasp {
                true => segment.load.nominal,
                false => Payload::NONE,
            };
            if pending.is_some_and(|(_, grasp)| grasp) {
                results.grasps_not_adopted += 1;
            }
            monitor.begin_payload_change(&prior);
            pending = Some((t, event.grasp));
            next += 1;
        }
        let raw = sensor.sensor(&row.wrench, t);
        let q = Measurement::encoder(&row.q);
        let Ok(status) = monitor.update(t, &raw, &q, &row.qd, &row.qdd) else {
            continue;
        };
        if status.event.is_some() {
            on_event(row.t);
        }
        let (Some(estimate), Some((start, grasp))) = (status.payload_adopted, pending) else {
            continue;
        };
        pending = None;
        if grasp {
            let truth = &segment.load.truth;
            let nominal = &segment.load.nominal;
            let mass_pct = |p: &Payload| 100.0 * (p.mass() - truth.mass()).abs() / truth.mass();
            results.mass_error_pct.push(mass_pct(&estimate.payload));
            results
                .com_error_mm
                .push(1e3 * (estimate.payload.com() - truth.com()).norm());
            results.nominal_mass_error_pct.push(mass_pct(nominal));
            results
                .nominal_com_error_mm
                .push(1e3 * (nominal.com() - truth.com()).norm());
            results.seconds_to_estimate.push(t - start);
        } else {
            results.release_mass_kg.push(estimate.payload.mass());
        }
    }
    if pending.is_some_and(|(_, grasp)| grasp) {
        results.grasps_not_adopted += 1;
    }
    t
}

/// A monitor tared on the segment's first rows at rest (before the first event).
fn tared(
    config: MonitorConfig,
    segment: &Segment,
    sensor: &mut Measurement,
) -> CollisionMonitor<Robot, N> {
    let first_event = segment.events.first().map_or(f64::INFINITY, |e| e.t);
    let rest: Vec<(Wrench, [f64; N])> = segment
        .rows
        .iter()
        .take_while(|r| r.t < first_event - 0.05)
        .map(|r| (sensor.sensor(&r.wrench, 0.0), Measurement::encoder(&r.q)))
        .collect();
    let mut monitor = CollisionMonitor::new(Robot, config).expect("valid settings");
    monitor
        .tare(rest.iter().map(|(w, q)| (w, q)))
        .expect("rest samples before the first grasp");
    monitor
}

/// Runs every contact trial `repeats` times with fresh noise and the contact-free cycles back
/// to back for `free_seconds`.
pub fn evaluate_carrying(
    data: &CarryingData,
    config: MonitorConfig,
    seed: u64,
    repeats: usize,
    free_seconds: f64,
) -> CarryingResults {
    let mut results = CarryingResults::default();
    for (k, trial) in data.trials.iter().enumerate() {
        for repeat in 0..repeats {
            let mut sensor = Measurement::new(trial_seed(seed, k, repeats, repeat));
            let mut monitor = tared(config, &trial.segment, &mut sensor);
            let mut detected = None;
            let mut early = 0;
            replay(
                &mut monitor,
                &mut sensor,
                &trial.segment,
                0.0,
                &mut results,
                |t| {
                    if t + 1e-9 < trial.onset {
                        early += 1;
                    } else if detected.is_none() {
                        detected = Some(t - trial.onset);
                    }
                },
            );
            results.false_alarms_before_onset_in_trials += early;
            let cell = match results.by_force.iter_mut().find(|f| f.0 == trial.peak_n) {
                Some(cell) => cell,
                None => {
                    results.by_force.push((trial.peak_n, 0, 0));
                    results.by_force.last_mut().expect("just pushed")
                }
            };
            cell.2 += 1;
            let heavy = trial.peak_n == 200.0 && trial.segment.load.truth.mass() >= HEAVY_KG;
            results.heavy_200n.1 += usize::from(heavy);
            if let Some(delay) = detected {
                cell.1 += 1;
                results.heavy_200n.0 += usize::from(heavy);
                if trial.peak_n == 200.0 {
                    results.delays_ms_200n.push(delay * 1e3);
                }
            }
        }
    }
    results.by_force.sort_by(|a, b| a.0.total_cmp(&b.0));
    // An hour and more of pick and place, each cycle with its own load, back to back.
    if let Some(first) = data.cycles.first() {
        let mut sensor = Measurement::new(seed ^ 0xca77);
        let mut monitor = tared(config, first, &mut sensor);
        let (mut t, mut false_positives) = (0.0, 0usize);
        'hour: loop {
            for cycle in &data.cycles {
                t = replay(&mut monitor, &mut sensor, cycle, t, &mut results, |_| {
                    false_positives += 1
                }) + 1e-3;
                if t >= free_seconds {
                    break 'hour;
                }
            }
        }
        results.false_positives = false_positives;
        results.collision_free_seconds = t;
    }
    results
}

/// The monitor's settings while carrying: the exact model's ([`exact_model_config`]) with the
/// default payload-change handling (0.5 s settling, 2 s of estimation; meanwhile 3x thresholds
/// plus 6 standard deviations of the running estimate's prediction), without the six axes'
/// combined test. A heavy load makes the servo track a little off where moves start and end
/// (its feed-forward has the load as entered, a few per cent off): that residual shows on
/// several axes together at about 60 % of their thresholds, as a contact would, and the
/// combined test raised it (6 to 10 false alarms in 10 minutes); each axis alone never did.
pub fn carrying_config() -> MonitorConfig {
    MonitorConfig {
        combined_threshold: 0.0,
        ..exact_model_config()
    }
}
