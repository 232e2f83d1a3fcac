//! The fused study (the base sensor and the drives' torques together) on one noise draw per
//! trial and five minutes of contact-free replay (the binary runs two draws and the hour):
//! friction identified from the drives, every 100 N contact detected, none raised without one,
//! the link and the point found by the joint residual and the base impulse together; and the
//! same with the joint monitor on the drive model identified from the joint torques.

use kuka_case_study::data::{kuka_model, Sensor};
use kuka_case_study::studies::fused::{FusedStudy, Localised};

#[test]
fn fused_detection_on_the_drives_dataset() {
    let study = FusedStudy::run(&kuka_model().unwrap(), 1, 300.0, Sensor::Ideal).unwrap();
    // The simulated friction (1 % and 1.5 % of each joint's peak torque) recovered from 20 s of
    // measured excitation within 5 %.
    let error = study.friction_error();
    let (viscous, coulomb) = (error.viscous, error.coulomb);
    assert!(viscous < 0.05 && coulomb < 0.05, "{viscous} {coulomb}");
    let r = &study.results;
    assert_eq!(r.detected_100n.detected, r.detected_100n.trials);
    assert!(r.delay_ms_p95().unwrap() <= 14.0);
    assert_eq!((r.false_positives, r.trial_false_alarms), (0, 0));
    assert!(r.collision_free_seconds >= 300.0);
    assert_eq!(r.without_joint_impulse, 0);
    // On the 100 N contacts the fit of both impulses finds the right link for about 96 %
    // over eight draws (base impulse alone: 93 %); this one draw has 32 of them, 28 right.
    // Over every force, with the 25 N and 50 N impacts, 92 % (90 %) over eight draws, 89 %
    // here. A draw is a small sample: the bounds leave room.
    let at_100n = |l: &Localised| l.peak_n == 100.0;
    let right =
        |keep: &dyn Fn(&Localised) -> bool, base_only| r.right_link_fraction(keep, base_only);
    assert!(right(&at_100n, false) > 0.8, "{}", right(&at_100n, false));
    assert!(
        right(&|_| true, false) > 0.85,
        "{}",
        right(&|_| true, false)
    );
    // Contact by contact, the joints' impulse brings more fits nearer than farther (this
    // draw: 99 against 59), the 100 N pushes to within about 16 mm; the impacts stay
    // noise-bound (README).
    let (nearer, farther) = r.nearer_and_farther_with_joints();
    assert!(nearer > farther + farther / 4, "{nearer} {farther}");
    let median =
        |keep: &dyn Fn(&Localised) -> bool| r.localisation_error_mm_median(keep, false).unwrap();
    assert!(median(&|l| at_100n(l) && !l.impact) < 20.0);
    assert!(median(&|_| true) < 40.0);

    // The joint monitor on the drive model identified from the same excitation's joint
    // torques (links, armature, friction; JointMonitor::with_drives) keeps the figures: every
    // 100 N contact, none raised without one, as fast; the links as often (this draw: 141 of
    // 158 right against 140 with the friction), the pushes as near (16.2 mm against 16.1).
    let d = &study.identified.results;
    assert_eq!(d.detected_100n.detected, d.detected_100n.trials);
    assert_eq!((d.false_positives, d.trial_false_alarms), (0, 0));
    assert!(d.delay_ms_p95().unwrap() <= r.delay_ms_p95().unwrap());
    assert_eq!(d.without_joint_impulse, 0);
    assert!(d.right_link_fraction(|_| true, false) >= right(&|_| true, false) - 0.02);
    let pushes = d.localisation_error_mm_median(|l| at_100n(l) && !l.impact, false);
    assert!(pushes.unwrap() < 20.0);
    // Its friction is the simulated one within 5 % (joint 2's viscous 4.5 % off, as
    // identify_friction's is 4.4 %).
    let drives = study.identified.drives();
    for (i, drive) in drives.iter().enumerate() {
        let (viscous, coulomb) = (
            study.true_friction.viscous[i],
            study.true_friction.coulomb[i],
        );
        assert!(
            (drive.friction.viscous / viscous - 1.0).abs() < 0.05,
            "{drives:?}"
        );
        assert!(
            (drive.friction.coulomb / coulomb - 1.0).abs() < 0.05,
            "{drives:?}"
        );
    }
}
