//! The README's compensation figures: the article's Table 2 goal, and the estimator behind
//! the estimated-state column.

use dh_dynamics::Wrench;
use kuka_case_study::data::load_simulation;
use kuka_case_study::measurement::estimate;
use kuka_case_study::studies::compensation::table2;
use kuka_case_study::{Robot, AXES, N};

#[test]
fn exact_state_beats_the_goal_on_every_axis() {
    let samples = load_simulation().unwrap();
    assert_eq!(samples.len(), 500);
    let simulation: Vec<Wrench> = samples.iter().map(|s| s.sensor).collect();
    let exact: Vec<Wrench> = samples
        .iter()
        .map(|s| Robot::base_wrench(&s.q, &s.qd, &s.qdd))
        .collect();
    for (axis, e) in AXES.iter().zip(table2(&exact, &simulation)) {
        assert!(e < 1e-6, "{axis}: {e} %"); // the goal is 0.01 %
    }
    // Something moves: the simulated force varies by kilonewtons.
    assert!(
        simulation
            .iter()
            .map(|w| w.force[0].abs())
            .fold(0.0, f64::max)
            > 1000.0
    );
}

#[test]
fn estimator_is_exact_on_polynomials_it_should_be() {
    // Second-order backward differences are exact for quadratics.
    let dt = 1e-3;
    let positions: Vec<[f64; N]> = (0..10)
        .map(|k| {
            let t = k as f64 * dt;
            [1.0 + 2.0 * t + 3.0 * t * t; N]
        })
        .collect();
    let (qd, qdd) = estimate(&positions, 6, dt).unwrap();
    let t = 6.0 * dt;
    assert!((qd[0] - (2.0 + 6.0 * t)).abs() < 1e-9, "{}", qd[0]);
    assert!((qdd[0] - 6.0).abs() < 1e-6, "{}", qdd[0]);
    assert!(estimate(&positions, 2, dt).is_none());
}
