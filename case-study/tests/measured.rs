//! The measured study (real sensor, motor encoders, drive torques; no commanded velocity or
//! acceleration) on one noise draw per trial and five minutes of contact-free replay (the
//! binary runs two draws and the hour): one identified file for both monitors, every 100 N
//! contact detected, none raised without one, with the exact model's thresholds; and the bound
//! that the encoders set, against the sensor's noise alone.

use kuka_case_study::data::kuka_model;
use kuka_case_study::measurement::Measurement;
use kuka_case_study::studies::measured::MeasuredStudy;

#[test]
fn measured_signals_only_on_the_drives_dataset() {
    let study = MeasuredStudy::run(&kuka_model().unwrap(), 1, 300.0).unwrap();

    // The identification from the measured excitation fits both signals to their noise: the
    // sensor's readings interpolated to the samples (the mean of two periods: 5 / sqrt(2)) and
    // the drives' torques (0.5 % of each joint's peak).
    let fit = &study.fit.identified;
    for (axis, rms) in fit.sensor_rms_after.iter().enumerate() {
        let noise = Measurement::SIGMA[axis] / 2f64.sqrt();
        assert!((rms / noise - 1.0).abs() < 0.05, "axis {axis}: {rms}");
    }
    for (i, (rms, peak)) in fit.torque_rms_after.iter().zip(study.peak).enumerate() {
        assert!(rms / (0.005 * peak) < 1.05, "joint {i}: {rms}");
    }
    // The simulated friction turns over 0.01 rad/s on every joint: found so.
    for joint in &fit.robot.joints {
        assert_eq!(joint.drive.friction.smoothing, 0.01, "{}", joint.name);
    }

    for (name, run) in [("exact", &study.exact), ("identified", &study.identified)] {
        let r = &run.results;
        assert_eq!(r.detected_100n.detected, r.detected_100n.trials, "{name}");
        assert_eq!((r.false_positives, r.trial_false_alarms), (0, 0), "{name}");
        assert!(r.collision_free_seconds >= 300.0);
        // The goal is 15 ms; the encoders hold it near 24 ms (the bound below).
        let p95 = r.delay_ms_p95().unwrap();
        assert!(p95 <= 30.0, "{name}: {p95}");
        let at_100n = |l: &kuka_case_study::studies::fused::Localised| l.peak_n == 100.0;
        let median = r.localisation_error_mm_median(at_100n, false).unwrap();
        assert!(median <= 35.0, "{name}: {median}");
        let right = r.right_link_fraction(at_100n, false);
        assert!(right >= 0.8, "{name}: {right}");
    }
    assert!(study.exact_thresholds_suffice(true) && study.exact_thresholds_suffice(false));

    // The identified model leaves the exact model's residual, to a few per cent.
    for (a, b) in study
        .identified
        .residual_rms
        .iter()
        .zip(study.exact.residual_rms)
    {
        assert!((a / b - 1.0).abs() < 0.05, "{a} against {b}");
    }
    // With exact positions the residual is the sensor's noise through the observer's filter
    // (sigma sqrt(a / (2 - a)), a = K dt / (1 + K dt)); with the motor encoders the
    // quantisation through the momentum comes on top, most on Fx and Mz (joint 1 turns
    // some 10^4 kg*m^2), and the observer's gain is higher.
    let k = kuka_case_study::studies::measured::exact_positions_config().gain;
    let a = k * 1e-3 / (1.0 + k * 1e-3);
    let floor = Measurement::SIGMA[0] * (a / (2.0 - a)).sqrt();
    for rms in study.bound.residual_rms {
        assert!((rms / floor - 1.0).abs() < 0.2, "{rms} against {floor}");
    }
    let encoders = study.exact.residual_rms;
    assert!(
        encoders[0] > 2.5 * floor && encoders[5] > 6.0 * floor,
        "{encoders:?}"
    );
    let bound = &study.bound.results;
    assert_eq!(bound.detected_100n.detected, bound.detected_100n.trials);
    assert!(bound.delay_ms_p95().unwrap() < study.exact.results.delay_ms_p95().unwrap());
}
