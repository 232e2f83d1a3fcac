//! The largest robot supported, 256 joints, compiles in a debug build with every generated
//! function used (rustc's debug-info builder once overflowed its stack on the deeply nested
//! `let` scopes of such code), and agrees with the f64 reference.

use dh_dynamics::RobotDynamics;

dh_dynamics::dh_robot!("tests/large/chain_256.yaml");

#[test]
fn a_256_joint_chain_builds_and_agrees_with_the_reference() {
    let q: [f64; 256] = core::array::from_fn(|i| (i as f64 * 0.37).sin());
    let qd: [f64; 256] = core::array::from_fn(|i| (i as f64 * 0.11).cos() * 0.5);
    let qdd: [f64; 256] = core::array::from_fn(|i| (i as f64 * 0.23).sin() * 2.0);
    let robot = Chain256;
    let (w, tau) = robot.base_wrench_and_joint_torques(&q, &qd, &qdd);
    let model = dh_dynamics::Robot::from_path(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/large/chain_256.yaml"
    ))
    .unwrap();
    let chain = dh_dynamics::model::Chain::new(&model);
    let reference = dh_dynamics::model::reference(&chain, &q, &qd, &qdd);
    let scale = reference.force.norm().max(reference.moment.norm());
    assert!((w.force - reference.force).norm() <= 1e-9 * scale);
    assert!((w.moment - reference.moment).norm() <= 1e-9 * scale);
    let tau_scale = reference
        .joint_torques
        .iter()
        .fold(0.0f64, |m, t| m.max(t.abs()));
    for (a, b) in tau.iter().zip(&reference.joint_torques) {
        assert!((a - b).abs() <= 1e-9 * tau_scale);
    }
    // The same quantities from their own bodies: equal to rounding (each body fuses the
    // products it does not share, docs/variants.md).
    let alone = robot.base_wrench(&q, &qd, &qdd);
    assert!((alone.force - w.force).norm() <= 1e-12 * scale);
    assert!((alone.moment - w.moment).norm() <= 1e-12 * scale);
    for (a, b) in robot.joint_torques(&q, &qd, &qdd).iter().zip(&tau) {
        assert!((a - b).abs() <= 1e-12 * tau_scale);
    }
    let g = robot.gravity_wrench(&q);
    assert!((g.force.norm() - 9.81 * robot.total_mass()).abs() < 1e-6 * g.force.norm());
    assert!(robot.capsules(&q).iter().all(Option::is_none));
}
