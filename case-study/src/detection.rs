//! Collision detection by the base sensor alone, evaluated on a collision dataset
//! (`validation/collision_data.py`: MuJoCo physics of the KUKA with known contacts) under the
//! seeded measurement model of [`crate::measurement`]: each contact trial replayed with
//! independent noise several times, the contact-free production cycles back to back with fresh
//! noise and drift until a simulated hour has passed; the figures, as printed and as
//! `summary.json` has them.

use crate::contact::TrueContact;
use crate::data::{Dataset, Row, Trial};
use crate::measurement::Measurement;
use crate::replay::{back_to_back, feed, tared, trial_seed, SAMPLE_PERIOD};
use crate::settings::settings_json;
use crate::stats::{fraction, median, percentile, Detections};
use crate::{Robot, N};
use dh_dynamics::{
    fit_contact, locate_contact, CollisionMonitor, ContactImpulse, MonitorConfig, RobotDynamics,
};

/// The contacts of one peak force.
#[derive(Default)]
pub struct ForceRow {
    pub force_n: f64,
    pub ramp: Detections,
    pub impact: Detections,
    /// Localisation errors, mm.
    pub ramp_errors: Vec<f64>,
    pub impact_errors: Vec<f64>,
}

impl ForceRow {
    /// Ramps and impacts together.
    pub fn detections(&self) -> Detections {
        self.ramp.and(self.impact)
    }

    /// The median localisation error of the impacts (`true`) or the ramps, mm.
    pub fn localisation_median(&self, impact: bool) -> Option<f64> {
        median(if impact {
            &self.impact_errors
        } else {
            &self.ramp_errors
        })
    }
}

/// A detected 100 N contact's delay.
#[derive(Clone, Copy, Debug)]
pub struct Delay {
    /// From the contact's onset to the event, ms.
    pub ms: f64,
    pub impact: bool,
    pub link: usize,
}

/// What the evaluation found.
pub struct DetectionResults {
    pub by_force: Vec<ForceRow>,
    /// Of the 100 N contacts, the fraction that even an ideal detector could not catch within
    /// 10 ms (see `oracle_snr_at_10ms`).
    pub beyond_10ms_for_any_detector_100n: f64,
    /// Every detected 100 N contact.
    pub delays_100n: Vec<Delay>,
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

impl DetectionResults {
    /// The 95th-percentile delay of the detected 100 N ramps (`false`) or impacts (`true`), ms.
    pub fn delay_ms_p95_of(&self, impact: bool) -> Option<f64> {
        let delays: Vec<f64> = (self.delays_100n.iter())
            .filter(|d| d.impact == impact)
            .map(|d| d.ms)
            .collect();
        percentile(&delays, 95.0)
    }

    /// The fraction of the contacts of peak force `force` detected.
    pub fn detection_rate(&self, force: f64) -> Option<f64> {
        (self.by_force.iter())
            .find(|r| r.force_n == force)
            .map(|r| r.detections().rate())
    }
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

/// Where one detected contact was put.
enum Localisation {
    /// No pusher could have reached the true point at the impulse's pose: left out.
    Unreachable,
    Fitted(Fit),
}

/// How near the localisation of one contact came.
struct Fit {
    /// Of the fit to the capsules, mm.
    error_mm: f64,
    right_link: bool,
    /// Of the line of action's first surface, mm, where it meets one.
    line_error_mm: Option<f64>,
}

/// One replay of one contact trial.
struct TrialReplay<'a> {
    trial: &'a Trial,
    /// Contacts raised before the onset.
    false_alarms: usize,
    /// From the onset to the first contact raised after it, s.
    delay: Option<f64>,
    /// `None` if the contact was not detected, had no impulse or the fit found no point.
    localisation: Option<Localisation>,
}

impl TrialReplay<'_> {
    fn fit(&self) -> Option<&Fit> {
        match &self.localisation {
            Some(Localisation::Fitted(fit)) => Some(fit),
            _ => None,
        }
    }
}

/// What the contact-free run gave.
struct ContactFree {
    false_positives: usize,
    seconds_in_alarm: f64,
    seconds: f64,
}

/// Runs every trial `repeats` times with fresh noise and the contact-free cycles for
/// `free_seconds`, `model` in the monitor and `robot` the truth the contacts are placed on.
pub fn evaluate<R: RobotDynamics<N> + Clone>(
    model: &R,
    data: &Dataset,
    robot: &dh_dynamics::Robot,
    config: MonitorConfig,
    seed: u64,
    repeats: usize,
    free_seconds: f64,
) -> DetectionResults {
    let rest = &data.free[0][..200.min(data.free[0].len())];
    let mut replays = Vec::new();
    for (k, trial) in data.trials.iter().enumerate() {
        for repeat in 0..repeats {
            let mut sensor = Measurement::new(trial_seed(seed, k, repeats, repeat));
            let monitor = tared(model.clone(), config, rest, &mut sensor);
            replays.push(replay_trial(monitor, sensor, trial, robot));
        }
    }
    let mut sensor = Measurement::new(seed ^ 0xf00d);
    let monitor = tared(model.clone(), config, rest, &mut sensor);
    let free = contact_free(monitor, sensor, &data.free, free_seconds);
    summarise(data, &replays, &free)
}

fn replay_trial<'a, R: RobotDynamics<N>>(
    mut monitor: CollisionMonitor<R, N>,
    mut sensor: Measurement,
    trial: &'a Trial,
    robot: &dh_dynamics::Robot,
) -> TrialReplay<'a> {
    let (mut false_alarms, mut delay, mut impulse) = (0, None, None);
    for row in &trial.rows {
        let Some(status) = feed(&mut monitor, &mut sensor, row, row.t) else {
            continue;
        };
        if let Some(event) = status.event {
            if event.time + 1e-9 < trial.onset {
                false_alarms += 1;
            } else if delay.is_none() {
                delay = Some(event.time - trial.onset);
            }
        }
        // The first contact's impulse, once it has cleared.
        if delay.is_some() && impulse.is_none() && !status.in_contact {
            impulse = monitor.contact_impulse();
        }
    }
    // Localised with the contact's impulse wrench (see `ContactImpulse`): until the end of
    // the trial if the contact has not cleared by then.
    let localisation = delay
        .and_then(|_| impulse.or_else(|| monitor.contact_impulse()))
        .and_then(|contact| localise(&contact, trial, robot));
    TrialReplay {
        trial,
        false_alarms,
        delay,
        localisation,
    }
}

fn localise(
    contact: &ContactImpulse<N>,
    trial: &Trial,
    robot: &dh_dynamics::Robot,
) -> Option<Localisation> {
    let truth = TrueContact::at(robot, &contact.pose, trial);
    if !truth.reachable(&contact.pose, trial.link) {
        return Some(Localisation::Unreachable);
    }
    let capsules = Robot::capsules(&contact.pose);
    let fit = fit_contact(&contact.impulse, &capsules, 0.0)?;
    let line = locate_contact(&contact.impulse, &capsules, 0.0);
    Some(Localisation::Fitted(Fit {
        error_mm: truth.error_mm(&fit.point),
        right_link: fit.link + 1 == trial.link,
        line_error_mm: line.map(|line| truth.error_mm(&line.point)),
    }))
}

/// A simulated hour and more without contact: the production cycles back to back.
fn contact_free<R: RobotDynamics<N>>(
    mut monitor: CollisionMonitor<R, N>,
    mut sensor: Measurement,
    cycles: &[Vec<Row>],
    seconds: f64,
) -> ContactFree {
    let (mut false_positives, mut seconds_in_alarm) = (0, 0.0);
    let seconds = back_to_back(cycles, seconds, |sample| {
        if let Some(status) = feed(&mut monitor, &mut sensor, sample.row, sample.t) {
            false_positives += usize::from(status.event.is_some());
            if status.in_contact {
                seconds_in_alarm += SAMPLE_PERIOD;
            }
        }
    });
    ContactFree {
        false_positives,
        seconds_in_alarm,
        seconds,
    }
}

/// The figures of every replay and the contact-free run.
fn summarise(data: &Dataset, replays: &[TrialReplay], free: &ContactFree) -> DetectionResults {
    let mut forces: Vec<f64> = data.trials.iter().map(|t| t.peak_n).collect();
    forces.sort_by(f64::total_cmp);
    forces.dedup();
    let fitted: Vec<&TrialReplay> = replays.iter().filter(|r| r.fit().is_some()).collect();
    let fits = || fitted.iter().filter_map(|r| r.fit());
    let errors = |keep: &dyn Fn(&Trial) -> bool| -> Vec<f64> {
        (fitted.iter())
            .filter(|r| keep(r.trial))
            .filter_map(|r| r.fit())
            .map(|fit| fit.error_mm)
            .collect()
    };
    let by_force = (forces.iter())
        .map(|&force_n| {
            let detections = |impact: bool| {
                let mut d = Detections::default();
                (replays.iter())
                    .filter(|r| r.trial.peak_n == force_n && r.trial.impact == impact)
                    .for_each(|r| d.add(r.delay.is_some()));
                d
            };
            ForceRow {
                force_n,
                ramp: detections(false),
                impact: detections(true),
                ramp_errors: errors(&|t| t.peak_n == force_n && !t.impact),
                impact_errors: errors(&|t| t.peak_n == force_n && t.impact),
            }
        })
        .collect();
    let delays_100n: Vec<Delay> = (replays.iter())
        .filter(|r| r.trial.peak_n == 100.0)
        .filter_map(|r| {
            r.delay.map(|delay| Delay {
                ms: delay * 1e3,
                impact: r.trial.impact,
                link: r.trial.link,
            })
        })
        .collect();
    let delays_ms: Vec<f64> = delays_100n.iter().map(|d| d.ms).collect();
    let all = errors(&|_| true);
    let line: Vec<f64> = fits().filter_map(|fit| fit.line_error_mm).collect();
    let right_link = fits().filter(|fit| fit.right_link).count();
    let unreachable = (replays.iter())
        .filter(|r| matches!(r.localisation, Some(Localisation::Unreachable)))
        .count();
    DetectionResults {
        beyond_10ms_for_any_detector_100n: beyond_10ms_for_any_detector(data),
        by_force,
        delays_100n,
        delay_ms_p95_100n: percentile(&delays_ms, 95.0),
        delay_ms_median_100n: median(&delays_ms),
        false_positives: free.false_positives,
        seconds_in_alarm: free.seconds_in_alarm,
        collision_free_seconds: free.seconds,
        trial_false_alarms: replays.iter().map(|r| r.false_alarms).sum(),
        localisation_error_mm_median: median(&all),
        localisation_error_mm_p90: percentile(&all, 90.0),
        localisation_error_mm_median_line: median(&line),
        localisation_error_mm_median_100n_up: median(&errors(&|t| t.peak_n >= 100.0)),
        localisation_error_mm_median_ramps: median(&errors(&|t| t.peak_n >= 100.0 && !t.impact)),
        localisation_error_mm_median_impacts: median(&errors(&|t| t.peak_n >= 100.0 && t.impact)),
        on_link_fraction: fraction(right_link, fitted.len()),
        unreachable_contacts: unreachable,
        localised_contacts: fitted.len(),
    }
}

/// Of the 100 N contacts, the fraction whose first 10 ms no detector could catch
/// ([`oracle_snr_at_10ms`] below [`ORACLE_SNR_NEEDED`]).
fn beyond_10ms_for_any_detector(data: &Dataset) -> f64 {
    let snr: Vec<f64> = (data.trials.iter())
        .filter(|t| t.peak_n == 100.0)
        .filter_map(|t| oracle_snr_at_10ms(t, Measurement::SIGMA[0]))
        .collect();
    let weak = snr.iter().filter(|&&s| s < ORACLE_SNR_NEEDED).count();
    fraction(weak, snr.len())
}

impl DetectionResults {
    /// The figures as `summary.json` has them.
    pub fn summary(&self) -> serde_json::Value {
        serde_json::json!({
            "detection_rate_100n": self.detection_rate(100.0),
            "delay_ms_p95": self.delay_ms_p95_100n,
            "delay_ms_p95_impacts": self.delay_ms_p95_of(true),
            "delay_ms_p95_ramps": self.delay_ms_p95_of(false),
            "delay_ms_median": self.delay_ms_median_100n,
            "false_positives": self.false_positives,
            "collision_free_seconds": self.collision_free_seconds,
            "false_alarms_before_onset_in_trials": self.trial_false_alarms,
            "localisation_error_mm_median": self.localisation_error_mm_median,
            "localisation_error_mm_p90": self.localisation_error_mm_p90,
            "localisation_error_mm_median_100n_and_up": self.localisation_error_mm_median_100n_up,
            "localisation_error_mm_median_ramps_100n_and_up": self.localisation_error_mm_median_ramps,
            "localisation_error_mm_median_impacts_100n_and_up": self.localisation_error_mm_median_impacts,
            "localised_on_the_right_link": self.on_link_fraction,
            "localised_contacts": self.localised_contacts,
            "localisation_error_mm_median_line_of_action": self.localisation_error_mm_median_line,
            "localisation_error_mm_median_by_force": self.by_force.iter().map(|f| serde_json::json!({
                "force_n": f.force_n,
                "ramp": f.localisation_median(false),
                "impact": f.localisation_median(true),
            })).collect::<Vec<_>>(),
            "unreachable_contacts_left_out": self.unreachable_contacts,
            "detection_rate_by_force": self.by_force.iter().map(|f| serde_json::json!({
                "force_n": f.force_n,
                "ramp": f.ramp.rate(),
                "impact": f.impact.rate(),
                "all": self.detection_rate(f.force_n),
                "trials": f.detections().trials,
            })).collect::<Vec<_>>(),
        })
    }

    /// [`DetectionResults::summary`] with the monitor's settings it ran with.
    pub fn summary_with_settings(&self, config: &MonitorConfig) -> serde_json::Value {
        let mut value = self.summary();
        value["monitor"] = settings_json(config);
        value
    }
}

/// Prints the detection table of `columns` (label, results), every one run with `config`:
/// detections by peak force, then each column's localisation by force and its summary line.
pub fn write_table(
    out: &mut String,
    config: &MonitorConfig,
    columns: &[(&str, &DetectionResults)],
) {
    outln!(
            out,
        "\nCollision detection (thresholds {} N / {} N*m + {} of the dynamic wrench, axes together {}, {} ms filter, {} samples debounce):",
        config.force_threshold, config.moment_threshold, config.dynamic_fraction, config.combined_threshold, config.filter_time_constant * 1e3, config.debounce_samples
    );
    let first = columns[0].1;
    outln!(
        out,
        "  peak force   ramps detected   impacts detected   {}",
        columns
            .iter()
            .map(|c| format!("{:<16}", c.0))
            .collect::<String>()
    );
    for (k, f) in first.by_force.iter().enumerate() {
        let rates: String = columns
            .iter()
            .map(|(_, r)| {
                format!(
                    "{:<16}",
                    format!(
                        "{:.1} %",
                        100.0 * r.detection_rate(r.by_force[k].force_n).unwrap_or(0.0)
                    )
                )
            })
            .collect();
        outln!(
            out,
            "  {:>7.0} N   {:>4}/{:<4}        {:>4}/{:<4}          {rates}",
            f.force_n,
            f.ramp.detected,
            f.ramp.trials,
            f.impact.detected,
            f.impact.trials
        );
    }
    for (label, r) in columns {
        outln!(
            out,
            "  {label}, median localisation error (contact impulse fitted to the capsules): {}",
            r.by_force
                .iter()
                .map(|f| format!(
                    "{:.0} N ramps {} impacts {}",
                    f.force_n,
                    mm(f.localisation_median(false)),
                    mm(f.localisation_median(true))
                ))
                .collect::<Vec<_>>()
                .join("; ")
        );
    }
    for (label, r) in columns {
        write_line(out, label, r);
    }
}

fn mm(v: Option<f64>) -> String {
    v.map_or("n/a".to_owned(), |v| format!("{v:.0} mm"))
}

/// One column's figures on one line.
fn write_line(out: &mut String, label: &str, r: &DetectionResults) {
    let ms = |v: Option<f64>| v.map_or("n/a".to_owned(), |v| format!("{v:.1} ms"));
    outln!(
            out,
        "  {label}: 100 N detected {:.1} %, delay median {} p95 {} (impacts {}, ramps {}); {} false positives in {:.0} s without contact; \
         localisation error median {} (>= 100 N: {}; ramps {}, impacts {}; p90 {}), right link {:.0} % ({} contacts; {} unreachable ones left out); {} alarms before onset",
        100.0 * r.detection_rate(100.0).unwrap_or(0.0),
        ms(r.delay_ms_median_100n),
        ms(r.delay_ms_p95_100n),
        ms(r.delay_ms_p95_of(true)),
        ms(r.delay_ms_p95_of(false)),
        r.false_positives,
        r.collision_free_seconds,
        mm(r.localisation_error_mm_median),
        mm(r.localisation_error_mm_median_100n_up),
        mm(r.localisation_error_mm_median_ramps),
        mm(r.localisation_error_mm_median_impacts),
        mm(r.localisation_error_mm_p90),
        100.0 * r.on_link_fraction,
        r.localised_contacts,
        r.unreachable_contacts,
        r.trial_false_alarms
    );
}
