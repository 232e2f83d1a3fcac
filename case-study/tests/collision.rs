//! The README's collision figures, on fewer noise draws and a minute of contact-free replay
//! (the binary runs eight draws and the hour).

use dh_dynamics::RuntimeRobot;
use kuka_case_study::data::{self, kuka_model, load_collision, Sensor};
use kuka_case_study::detection::evaluate;
use kuka_case_study::settings::{exact_model_config, identified_model_config};
use kuka_case_study::studies::mismatch::identify;
use kuka_case_study::{Robot, N};

#[test]
fn collision_detection_with_the_exact_model() {
    let model = kuka_model().unwrap();
    let data = load_collision(data::COLLISION, Sensor::Ideal).unwrap();
    // Each trial with two noise draws and a minute of contact-free replay here; the
    // binary runs eight draws and the hour.
    let r = evaluate(&Robot, &data, &model, exact_model_config(), 2026, 2, 60.0);
    // The goals met: detection, no false alarms, impacts detected within 10 ms.
    assert!(
        r.detection_rate(100.0).unwrap() >= 0.99,
        "{:?}",
        r.detection_rate(100.0)
    );
    assert_eq!((r.false_positives, r.trial_false_alarms), (0, 0));
    assert!(r.delay_ms_p95_of(true).unwrap() <= 10.0);
    // Pushes, and contacts of 100 N and more, localise within the 20 mm goal.
    assert!(r.localisation_error_mm_median_ramps.unwrap() <= 20.0);
    assert!(r.localisation_error_mm_median_100n_up.unwrap() <= 20.0);
    // Where the goals are missed (README: what limits it), do not get worse than now.
    assert!(r.delay_ms_p95_100n.unwrap() <= 15.0);
    assert!(r.localisation_error_mm_median.unwrap() <= 35.0);
    // The fit to the capsules does better than following the line of action.
    assert!(r.localisation_error_mm_median.unwrap() < r.localisation_error_mm_median_line.unwrap());
    // The README's claim: some 100 N contacts show too little in their first 10 ms for any
    // detector, so the 10 ms goal for the 95th percentile is out of reach.
    assert!(r.beyond_10ms_for_any_detector_100n > 0.05);
    // Localisation gets better with force, as it must with fixed sensor noise.
    let impacts: Vec<f64> = r
        .by_force
        .iter()
        .map(|f| f.localisation_median(true).unwrap())
        .collect();
    assert!(impacts.windows(2).all(|w| w[1] < w[0]), "{impacts:?}");
}

#[test]
fn identification_brings_the_mismatched_robot_back() {
    let model = kuka_model().unwrap();
    let data = load_collision(data::COLLISION_MISMATCH, Sensor::Ideal).unwrap();
    // Every 10th sample of the excitation here; the binary takes all of them.
    let identified = identify(&data, &model, 2029, 10).unwrap();
    // From hundreds of N*m down to the sensor's noise (5 N, 5 N*m) and a little.
    assert!(
        identified.rms_before[4] > 100.0,
        "{:?}",
        identified.rms_before
    );
    assert!(
        identified.rms_after.iter().all(|&r| r < 7.0),
        "{:?}",
        identified.rms_after
    );
    // The identified robot is a valid robot file.
    let text = dh_dynamics::model::robot_file::to_yaml(&identified.robot, "identified", "test");
    assert!(dh_dynamics::Robot::parse("identified.yaml", &text).is_ok());
    let identified_kuka = RuntimeRobot::<N>::new(identified.robot.clone()).unwrap();
    let r = evaluate(
        &identified_kuka,
        &data,
        &model,
        identified_model_config(),
        2030,
        1,
        60.0,
    );
    assert!(r.detection_rate(100.0).unwrap() >= 0.99);
    assert_eq!((r.false_positives, r.trial_false_alarms), (0, 0));
    assert!(r.localisation_error_mm_median_100n_up.unwrap() <= 30.0);
}
