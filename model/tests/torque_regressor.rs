//! The joint-torque regressor against the recursion: Y(q, qd, qdd) pi is the reference's joint
//! torques on every bundled robot (modified D-H: the Panda and the KUKA; standard: the Stanford
//! arm, which has a prismatic joint) at random states, and the base body never shows.

use dh_model::base_parameters::{full_parameters, full_torque_regressor};
use dh_model::random::SplitMix;
use dh_model::{reference, Chain, JointKind};

fn robot(name: &str) -> dh_model::Robot {
    let path = format!("{}/../robots/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap();
    dh_model::parse_robot(&path, &text).unwrap()
}

#[test]
fn the_regressor_times_the_parameters_is_the_recursions_torques() {
    for name in ["franka_panda.yaml", "kuka_kr1000.yaml", "stanford_arm.yaml"] {
        let robot = robot(name);
        let chain = Chain::without_regrouping(&robot);
        let pi = nalgebra::DVector::from_vec(full_parameters(&chain));
        let n = robot.dof();
        let mut random = SplitMix(11);
        for _ in 0..20 {
            let mut draw = |scale: f64| -> Vec<f64> {
                (0..n).map(|_| random.uniform(-scale, scale)).collect()
            };
            let (q, qd, qdd) = (draw(3.0), draw(2.0), draw(5.0));
            let y = full_torque_regressor(&chain, &q, &qd, &qdd);
            assert_eq!(y.shape(), (n, 10 * (n + 1)));
            assert!(y.columns(0, 10).iter().all(|v| *v == 0.0), "{name}");
            let tau = &y * &pi;
            let expected = reference(&chain, &q, &qd, &qdd).joint_torques;
            let scale = expected.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for i in 0..n {
                assert!(
                    (tau[i] - expected[i]).abs() <= 1e-10 * scale,
                    "{name} joint {}: {} vs {}",
                    i + 1,
                    tau[i],
                    expected[i]
                );
            }
        }
    }
    // The Stanford arm's third joint slides: the test covers the prismatic row.
    assert!(robot("stanford_arm.yaml")
        .joints
        .iter()
        .any(|j| j.kind == JointKind::Prismatic));
}
