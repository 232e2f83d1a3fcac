//! Random robots (DOF 1-12, both conventions, both joint types, every unit, random sensor
//! poses and random physically valid inertias with products of inertia): the simplified graph
//! that becomes the generated code agrees with the f64 reference.

use dh_codegen::parse_robot;
use dh_codegen::{record, Function};
use dh_core::Payload;
use dh_model::{reference, reference_with_payload, Chain};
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
        // A payload of up to 5 kg, 0.3 m off {N}, with products of inertia.
        let [a, b, c, d, e, f] = std::array::from_fn(|k| random_states(seed ^ (k as u64 + 1), 1)[0].0[0] / 3.0);
        let payload = Payload::new(
            5.0 * a.abs(),
            [0.3 * b, 0.3 * c, 0.3 * d],
            [0.3 + 0.05 * e, 0.3 + 0.05 * f, 0.3, 0.01 * a, -0.01 * b, 0.01 * c],
        ).map_err(|e| TestCaseError::fail(e.to_string()))?;
        let pl = payload.parameters();
        for (q, qd, qdd) in random_states(seed, n) {
            let zeros = vec![0.0; n];
            for (function, rec) in &recorded {
                let (qd, qdd) = if function.static_only() { (&zeros, &zeros) } else { (&qd, &qdd) };
                let out = rec.evaluate_with_payload(&q, qd, qdd, &pl);
                // The reference regroups nothing of the payload: any depth the generator chose
                // must agree with it.
                let source = match function.with_payload() {
                    true => reference_with_payload(&chain, &q, qd, qdd, &pl),
                    false => reference(&chain, &q, qd, qdd),
                };
                let wrench: Vec<f64> = source.force.iter().chain(source.moment.iter()).copied().collect();
                match function.without_payload() {
                    Function::JointTorques => close(&out, &source.joint_torques, "joint_torques")?,
                    Function::PayloadRegressor => {
                        // base_wrench + Y p is the wrench with the payload.
                        let with = reference_with_payload(&chain, &q, qd, qdd, &pl);
                        let predicted: Vec<f64> = (0..6)
                            .map(|r| wrench[r] + (0..10).map(|k| out[r * 10 + k] * pl[k]).sum::<f64>())
                            .collect();
                        let expected: Vec<f64> = with.force.iter().chain(with.moment.iter()).copied().collect();
                        close(&predicted, &expected, "regressor")?;
                    }
                    _ => {
                        close(&out[..3], &wrench[..3], "force")?;
                        close(&out[3..6], &wrench[3..], "torque")?;
                        let torques = match function.without_payload() {
                            Function::BaseWrenchAndJointTorques => &source.joint_torques[..],
                            _ => &[],
                        };
                        close(&out[6..], torques, "joint_torques")?;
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
