//! Random robots (DOF 1-12, both conventions, both joint types, every unit, random sensor
//! poses and random physically valid inertias with products of inertia): the simplified graph
//! that becomes the generated code agrees with the f64 reference.

use dh_codegen::parse_robot;
use dh_codegen::{record, Function};
use dh_model::{reference, Chain};
mod support;
use proptest::prelude::*;
use proptest::test_runner::Config;
use support::random_robot::robot_file;

/// Five joint states (q, qd, qdd) from a seed; xorshift is enough for test states.
fn random_states(seed: u64, n: usize) -> Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> {
    let mut rng = seed | 1; // xorshift never leaves 0
    let mut next = move || {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        (rng >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    (0..5)
        .map(|_| {
            let q = (0..n).map(|_| 3.0 * next()).collect();
            let qd = (0..n).map(|_| 2.0 * next()).collect();
            let qdd = (0..n).map(|_| 5.0 * next()).collect();
            (q, qd, qdd)
        })
        .collect()
}

fn close(generated: &[f64], expected: &[f64], what: &str) -> Result<(), TestCaseError> {
    let scale = expected.iter().fold(1e-9f64, |m, v| m.max(v.abs()));
    for (k, (g, e)) in generated.iter().zip(expected).enumerate() {
        prop_assert!(
            (g - e).abs() <= 1e-12 * scale,
            "{what}[{k}]: generated {g} vs reference {e} (scale {scale})"
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(Config { cases: 200, ..Config::default() })]

    #[test]
    fn generated_graph_matches_reference(text in robot_file(), seed in any::<u64>()) {
        let robot = parse_robot("random.yaml", &text).map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
        let chain = Chain::new(&robot);
        let n = robot.dof();
        let recorded: Vec<_> = Function::ALL.iter().map(|&f| (f, record(&chain, f))).collect();
        for (q, qd, qdd) in random_states(seed, n) {
            let full = reference(&chain, &q, &qd, &qdd);
            let zeros = vec![0.0; n];
            let still = reference(&chain, &q, &zeros, &zeros);
            for (function, rec) in &recorded {
                let out = rec.evaluate(&q, &qd, &qdd);
                let source = if *function == Function::GravityWrench { &still } else { &full };
                let wrench: Vec<f64> = source.force.iter().chain(source.moment.iter()).copied().collect();
                match function {
                    Function::JointTorques => close(&out, &source.joint_torques, "joint_torques")?,
                    _ => {
                        close(&out[..3], &wrench[..3], "force")?;
                        close(&out[3..6], &wrench[3..], "torque")?;
                        close(&out[6..], if *function == Function::BaseWrenchAndJointTorques { &source.joint_torques } else { &[] }, "joint_torques")?;
                    }
                }
            }
        }
    }
}

proptest! {
    #![proptest_config(Config { cases: 200, ..Config::default() })]

    /// Regrouping inertial parameters changes no output.
    #[test]
    fn regrouping_changes_nothing(text in robot_file(), seed in any::<u64>()) {
        let robot = parse_robot("random.yaml", &text).map_err(|e| TestCaseError::fail(e.to_string()))?;
        let (regrouped, plain) = (Chain::new(&robot), Chain::without_regrouping(&robot));
        let n = robot.dof();
        for (q, qd, qdd) in random_states(seed, n) {
            let (a, b) = (reference(&regrouped, &q, &qd, &qdd), reference(&plain, &q, &qd, &qdd));
            close(a.force.as_slice(), b.force.as_slice(), "force")?;
            close(a.moment.as_slice(), b.moment.as_slice(), "torque")?;
            close(&a.joint_torques, &b.joint_torques, "joint torques")?;
        }
    }
}
