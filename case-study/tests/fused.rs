//! Issue 12's fused evaluation on one noise draw per trial and five minutes of contact-free
//! replay (the binary runs two draws and the hour): friction identified from the drives, every
//! 100 N contact detected, none raised without one, the link found by the joint residual and
//! the base impulse together.

use kuka_case_study::data::kuka_model;
use kuka_case_study::fused::FusedStudy;

#[test]
fn fused_detection_on_the_drives_dataset() {
    let study = FusedStudy::run(&kuka_model().unwrap(), 1, 300.0).unwrap();
    // The simulated friction (1 % and 1.5 % of each joint's peak torque) recovered from 20 s of
    // measured excitation within 5 %.
    let (viscous, coulomb) = study.friction_error();
    assert!(viscous < 0.05 && coulomb < 0.05, "{viscous} {coulomb}");
    let r = &study.results;
    assert_eq!(r.detected_100n.0, r.detected_100n.1);
    assert!(r.delay_ms_p95().unwrap() <= 14.0);
    assert_eq!((r.false_positives, r.trial_false_alarms), (0, 0));
    assert!(r.collision_free_seconds >= 300.0);
    // Base-only localisation finds the right link for 88 % of contacts (summary.json's
    // collision.localised_on_the_right_link); restricted to the links the joint residual
    // allows, about 90 %.
    assert!(
        r.right_link_fraction() > 0.85,
        "{}",
        r.right_link_fraction()
    );
    assert!(r.localisation_error_mm_median().unwrap() < 40.0);
}
