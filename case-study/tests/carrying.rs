//! The carrying figures (loads of 100 to 1000 kg, payloads announced, estimated and adopted,
//! contacts while carrying) on one noise draw per trial and five minutes of
//! contact-free replay (the binary runs four draws and the hour).

use kuka_case_study::data::carrying::{load_carrying, CARRYING};
use kuka_case_study::data::Sensor;
use kuka_case_study::stats::p95;
use kuka_case_study::studies::carrying::{carrying_config, evaluate_carrying};

#[test]
fn carrying_loads_meets_the_goals() {
    let data = load_carrying(CARRYING, Sensor::Ideal).unwrap();
    assert!(data.cycles.len() >= 10 && data.trials.len() >= 48);
    let r = evaluate_carrying(&data, carrying_config(), 2031, 1, 300.0);
    // Every grasp's estimate adopted, within 0.5 % and 5 mm (the goals), 2.5 s after the
    // grasp (0.5 s settling, then 2 s of motion).
    let payload = &r.payload;
    assert_eq!(payload.grasps_not_adopted, 0);
    assert!(p95(&payload.mass_error_pct).unwrap() < 0.5);
    assert!(p95(&payload.com_error_mm).unwrap() < 5.0);
    let slowest = payload
        .seconds_to_estimate
        .iter()
        .copied()
        .fold(0.0, f64::max);
    assert!((2.4..2.6).contains(&slowest), "{slowest}");
    // The loads as entered are off by up to 5 % and 20 mm: the estimate does better.
    assert!(
        p95(&payload.nominal_mass_error_pct).unwrap() > 5.0 * p95(&payload.mass_error_pct).unwrap()
    );
    // Releases leave nothing behind.
    assert!(p95(&payload.release_mass_kg).unwrap() < 5.0);
    // Contacts while carrying: every 200 N one raised, the heaviest loads included; no alarm
    // before a contact or in the contact-free replay.
    assert!(r.detection_rate(200.0).unwrap() >= 0.99);
    assert!(r.heavy_200n.trials > 0 && r.heavy_200n.detected == r.heavy_200n.trials);
    assert_eq!(
        (r.false_positives, r.false_alarms_before_onset_in_trials),
        (0, 0)
    );
    assert!(r.collision_free_seconds >= 300.0);
}
