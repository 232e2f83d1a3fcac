//! Carrying loads ([`crate::data::carrying`]), replayed under the seeded measurement model of
//! [`crate::measurement`]. The controller announces each grasp (with the load as entered) and
//! each release to the monitor, which estimates and adopts the payload
//! ([`dh_dynamics::PayloadChangeConfig`]). Figures: how far each adopted payload is from the
//! truth and how long it took; whether contacts while carrying are raised; false alarms over
//! an hour of cycles back to back, each cycle with its own load.

use crate::data::carrying::{load_carrying, CarryingData, CarryingTrial, Segment, CARRYING};
use crate::data::Sensor;
use crate::measurement::Measurement;
use crate::replay::{feed, tared, trial_seed, SAMPLE_PERIOD};
use crate::settings::{exact_model_config, settings_json, HOUR};
use crate::stats::{max, p95, Detections};
use crate::{Robot, N};
use dh_dynamics::{CollisionMonitor, MonitorConfig, Payload};

/// How often each contact trial while carrying is replayed with fresh noise.
pub const CARRYING_REPEATS: usize = 4;

/// Loads from this mass on count as the rated load (the goal's "carrying 1000 kg"), kg.
pub const HEAVY_KG: f64 = 900.0;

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

/// What the adopted payload estimates came to, over the trials and the contact-free run.
#[derive(Default)]
pub struct PayloadFigures {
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
}

impl PayloadFigures {
    /// An estimate adopted after the grasp of `load` announced `seconds` before.
    fn grasp(&mut self, estimate: &Payload, load: &crate::data::carrying::Load, seconds: f64) {
        let truth = &load.truth;
        let mass_pct = |p: &Payload| 100.0 * (p.mass() - truth.mass()).abs() / truth.mass();
        let com_mm = |p: &Payload| 1e3 * (p.com() - truth.com()).norm();
        self.mass_error_pct.push(mass_pct(estimate));
        self.com_error_mm.push(com_mm(estimate));
        self.nominal_mass_error_pct.push(mass_pct(&load.nominal));
        self.nominal_com_error_mm.push(com_mm(&load.nominal));
        self.seconds_to_estimate.push(seconds);
    }
}

/// The contacts of one peak force while carrying.
#[derive(Clone, Copy, Debug)]
pub struct ForceDetections {
    pub force_n: f64,
    pub detections: Detections,
}

/// What the evaluation found.
#[derive(Default)]
pub struct CarryingResults {
    pub payload: PayloadFigures,
    /// Contacts while carrying, by peak force.
    pub by_force: Vec<ForceDetections>,
    /// Delays of the detected 200 N contacts, ms.
    pub delays_ms_200n: Vec<f64>,
    /// 200 N contacts while carrying [`HEAVY_KG`] or more.
    pub heavy_200n: Detections,
    pub false_alarms_before_onset_in_trials: usize,
    pub false_positives: usize,
    pub collision_free_seconds: f64,
}

impl CarryingResults {
    /// The fraction of the contacts of peak force `force` raised.
    pub fn detection_rate(&self, force: f64) -> Option<f64> {
        (self.by_force.iter())
            .find(|f| f.force_n == force)
            .map(|f| f.detections.rate())
    }
}

/// A payload change announced and not yet adopted.
#[derive(Clone, Copy)]
struct Announced {
    /// When, in the run's time, s.
    at: f64,
    grasp: bool,
}

/// Replays one segment from time `offset` on `monitor`, announcing its events, into
/// `payload`. Calls `on_event` for every contact raised, with the segment's own time; returns
/// the run's time at the last row.
fn replay(
    monitor: &mut CollisionMonitor<Robot, N>,
    sensor: &mut Measurement,
    segment: &Segment,
    offset: f64,
    payload: &mut PayloadFigures,
    mut on_event: impl FnMut(f64),
) -> f64 {
    let mut next = 0;
    let mut pending: Option<Announced> = None;
    let mut t = offset;
    for row in &segment.rows {
        t = offset + row.t;
        while let Some(event) = segment.events.get(next).filter(|e| e.t <= row.t + 1e-9) {
            let prior = match event.grasp {
                true => segment.load.nominal,
                false => Payload::NONE,
            };
            if pending.is_some_and(|p| p.grasp) {
                payload.grasps_not_adopted += 1;
            }
            monitor.begin_payload_change(&prior);
            pending = Some(Announced {
                at: t,
                grasp: event.grasp,
            });
            next += 1;
        }
        let Some(status) = feed(monitor, sensor, row, t) else {
            continue;
        };
        if status.event.is_some() {
            on_event(row.t);
        }
        let (Some(estimate), Some(announced)) = (status.payload_adopted, pending) else {
            continue;
        };
        pending = None;
        if announced.grasp {
            payload.grasp(&estimate.payload, &segment.load, t - announced.at);
        } else {
            payload.release_mass_kg.push(estimate.payload.mass());
        }
    }
    if pending.is_some_and(|p| p.grasp) {
        payload.grasps_not_adopted += 1;
    }
    t
}

/// A monitor tared on the segment's first rows at rest (until 50 ms before the first event).
fn tared_at_rest(
    config: MonitorConfig,
    segment: &Segment,
    sensor: &mut Measurement,
) -> CollisionMonitor<Robot, N> {
    let first_event = segment.events.first().map_or(f64::INFINITY, |e| e.t);
    let rest = (segment.rows.iter())
        .take_while(|r| r.t < first_event - 0.05)
        .count();
    tared(Robot, config, &segment.rows[..rest], sensor)
}

/// One replay of a contact while carrying.
struct CarriedContact {
    peak_n: f64,
    /// Whether a 200 N contact while carrying [`HEAVY_KG`] or more.
    heavy_200n: bool,
    /// Contacts raised before the onset.
    early: usize,
    /// From the onset to the first contact raised after it, s.
    delay: Option<f64>,
}

fn replay_trial(
    mut monitor: CollisionMonitor<Robot, N>,
    mut sensor: Measurement,
    trial: &CarryingTrial,
    payload: &mut PayloadFigures,
) -> CarriedContact {
    let (mut early, mut delay) = (0, None);
    replay(
        &mut monitor,
        &mut sensor,
        &trial.segment,
        0.0,
        payload,
        |t| {
            if t + 1e-9 < trial.onset {
                early += 1;
            } else if delay.is_none() {
                delay = Some(t - trial.onset);
            }
        },
    );
    CarriedContact {
        peak_n: trial.peak_n,
        heavy_200n: trial.peak_n == 200.0 && trial.segment.load.truth.mass() >= HEAVY_KG,
        early,
        delay,
    }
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
    let mut payload = PayloadFigures::default();
    let mut contacts = Vec::new();
    for (k, trial) in data.trials.iter().enumerate() {
        for repeat in 0..repeats {
            let mut sensor = Measurement::new(trial_seed(seed, k, repeats, repeat));
            let monitor = tared_at_rest(config, &trial.segment, &mut sensor);
            contacts.push(replay_trial(monitor, sensor, trial, &mut payload));
        }
    }
    let mut results = tally(&contacts);
    // An hour and more of pick and place, each cycle with its own load, back to back.
    if let Some(first) = data.cycles.first() {
        let mut sensor = Measurement::new(seed ^ 0xca77);
        let mut monitor = tared_at_rest(config, first, &mut sensor);
        let (mut t, mut false_positives) = (0.0, 0usize);
        'hour: loop {
            for cycle in &data.cycles {
                let on_event = |_: f64| false_positives += 1;
                t = replay(&mut monitor, &mut sensor, cycle, t, &mut payload, on_event)
                    + SAMPLE_PERIOD;
                if t >= free_seconds {
                    break 'hour;
                }
            }
        }
        results.false_positives = false_positives;
        results.collision_free_seconds = t;
    }
    results.payload = payload;
    results
}

/// The contacts' figures.
fn tally(contacts: &[CarriedContact]) -> CarryingResults {
    let mut forces: Vec<f64> = contacts.iter().map(|c| c.peak_n).collect();
    forces.sort_by(f64::total_cmp);
    forces.dedup();
    let by_force = (forces.into_iter())
        .map(|force_n| {
            let mut detections = Detections::default();
            (contacts.iter())
                .filter(|c| c.peak_n == force_n)
                .for_each(|c| detections.add(c.delay.is_some()));
            ForceDetections {
                force_n,
                detections,
            }
        })
        .collect();
    let mut heavy_200n = Detections::default();
    (contacts.iter())
        .filter(|c| c.heavy_200n)
        .for_each(|c| heavy_200n.add(c.delay.is_some()));
    CarryingResults {
        by_force,
        delays_ms_200n: (contacts.iter())
            .filter(|c| c.peak_n == 200.0)
            .filter_map(|c| c.delay.map(|d| d * 1e3))
            .collect(),
        heavy_200n,
        false_alarms_before_onset_in_trials: contacts.iter().map(|c| c.early).sum(),
        ..CarryingResults::default()
    }
}

/// The carrying evaluation on [`CARRYING`] with [`carrying_config`]: each trial
/// [`CARRYING_REPEATS`] times, the contact-free cycles for [`HOUR`].
pub struct CarryingStudy {
    pub config: MonitorConfig,
    pub results: CarryingResults,
}

impl CarryingStudy {
    pub fn run(sensor: Sensor) -> Result<Self, String> {
        let config = carrying_config();
        let data = load_carrying(CARRYING, sensor)?;
        let results = evaluate_carrying(&data, config, 2031, CARRYING_REPEATS, HOUR);
        Ok(CarryingStudy { config, results })
    }

    pub fn report(&self, out: &mut String) {
        let (r, p) = (&self.results, &self.results.payload);
        let fmt = |v: Option<f64>| v.map_or("-".to_owned(), |v| format!("{v:.3}"));
        outln!(out, "\nCarrying loads of 100 to 1000 kg (payload announced at each grasp and release, estimated, adopted):");
        outln!(
            out,
            "  grasps: {} adopted, {} not; mass error p95 {} % (entered load {} %), COM error p95 {} mm (entered {} mm), {} s from grasp to adoption",
            p.mass_error_pct.len(),
            p.grasps_not_adopted,
            fmt(p95(&p.mass_error_pct)),
            fmt(p95(&p.nominal_mass_error_pct)),
            fmt(p95(&p.com_error_mm)),
            fmt(p95(&p.nominal_com_error_mm)),
            fmt(max(&p.seconds_to_estimate)),
        );
        for f in &r.by_force {
            outln!(
                out,
                "  {} N contacts while carrying: {} of {} raised",
                f.force_n,
                f.detections.detected,
                f.detections.trials
            );
        }
        outln!(
            out,
            "  200 N contacts while carrying 900 kg or more: {} of {} raised",
            r.heavy_200n.detected,
            r.heavy_200n.trials
        );
        outln!(
            out,
            "  contact-free: {} false alarms in {:.0} s; {} alarms before onset in the trials",
            r.false_positives,
            r.collision_free_seconds,
            r.false_alarms_before_onset_in_trials
        );
    }

    /// `summary.json`'s `payload` and `collision_carrying`.
    pub fn summary(&self) -> serde_json::Value {
        let (r, p) = (&self.results, &self.results.payload);
        serde_json::json!({
            "payload": {
                "grasps": p.mass_error_pct.len(),
                "grasps_not_adopted": p.grasps_not_adopted,
                "mass_error_pct_p95": p95(&p.mass_error_pct),
                "mass_error_pct_max": max(&p.mass_error_pct),
                "com_error_mm_p95": p95(&p.com_error_mm),
                "com_error_mm_max": max(&p.com_error_mm),
                "seconds_to_estimate": max(&p.seconds_to_estimate),
                "nominal_mass_error_pct_p95": p95(&p.nominal_mass_error_pct),
                "nominal_com_error_mm_p95": p95(&p.nominal_com_error_mm),
                "release_mass_kg_p95": p95(&p.release_mass_kg),
                "monitor": settings_json(&self.config),
            },
            "collision_carrying": {
                "detection_rate_200n": r.detection_rate(200.0),
                "detection_rate_200n_carrying_900kg_and_more": r.heavy_200n.rate(),
                "trials_200n_carrying_900kg_and_more": r.heavy_200n.trials,
                "delay_ms_p95_200n": p95(&r.delays_ms_200n),
                "false_positives": r.false_positives,
                "collision_free_seconds": r.collision_free_seconds,
                "false_alarms_before_onset_in_trials": r.false_alarms_before_onset_in_trials,
                "detection_rate_by_force": r.by_force.iter().map(|f| serde_json::json!({
                    "force_n": f.force_n,
                    "rate": f.detections.rate(),
                    "trials": f.detections.trials,
                })).collect::<Vec<_>>(),
            },
        })
    }
}
