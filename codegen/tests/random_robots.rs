//! Random robots (DOF 1-12, both conventions, both joint types, every unit, random sensor
//! poses and random physically valid inertias with products of inertia): the simplified graph
//! that becomes the generated code agrees with the f64 reference.

use dh_codegen::api::Kind;
use dh_codegen::parse_robot;
use dh_codegen::symbolic::Input;
use dh_codegen::{record, Function};
use dh_core::Payload;
use dh_model::joint_space::{self, Carried, MassMatrixMethod};
use dh_model::{reference, reference_with_payload, Chain};
mod support;
use proptest::prelude::*;
use proptest::test_runner::Config;
use support::physics;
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
    #![proptest_config(Config { cases: support::cases(50, 200), ..Config::default() })]

    #[test]
    fn generated_graph_matches_reference(text in robot_file(), seed in any::<u64>()) {
        let robot = parse_robot("random.yaml", &text).map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
        let chain = Chain::new(&robot);
        let n = robot.dof();
        // Kinematics is compared with Pinocchio's frames in the facade's tests.
        let recorded: Vec<_> = Function::all()
            .filter(|f| f.row.kind != Kind::Kinematics)
            .map(|f| (f, record(&robot, &chain, f)))
            .collect();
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
                if function.joint_space() {
                    check_joint_space(*function, rec, &recorded, &chain, (&q, &qd, &qdd), &pl)?;
                    continue;
                }
                let (qd, qdd) = if function.reads("qd") { (&qd, &qdd) } else { (&zeros, &zeros) };
                let out = rec.evaluate_with_payload(&q, qd, qdd, &pl);
                // The reference regroups nothing of the payload: any depth the generator chose
                // must agree with it.
                let source = match function.with_payload() {
                    true => reference_with_payload(&chain, &q, qd, qdd, &pl),
                    false => reference(&chain, &q, qd, qdd),
                };
                let wrench: Vec<f64> = source.force.iter().chain(source.moment.iter()).copied().collect();
                match function.row.name {
                    // Each link's (and the payload's) textbook momentum, about {S}, in {S}.
                    "base_momentum" => {
                        let o = robot.sensor.origin;
                        let (mut p, mut l) = physics::momentum(&robot, &q, qd, &o);
                        if function.with_payload() {
                            let carried = (payload.mass(), &payload.com(), &payload.inertia_about_com());
                            let (pp, pa) = physics::carried_momentum(&robot, &q, qd, &o, carried);
                            (p, l) = (p + pp, l + pa);
                        }
                        let rt = robot.sensor.rotation().transpose();
                        close(&out[..3], (rt * p).as_slice(), "linear momentum")?;
                        close(&out[3..], (rt * l).as_slice(), "angular momentum")?;
                    }
                    // The random files have no drives: their drive torques are the links'.
                    "joint_torques" | "drive_torques" => {
                        close(&out, &source.joint_torques, function.row.name)?
                    }
                    "payload_regressor" => {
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
                        let torques = match function.row.name {
                            "base_wrench_and_joint_torques" => &source.joint_torques[..],
                            _ => &[],
                        };
                        close(&out[6..], torques, "joint_torques")?;
                    }
                }
            }
        }
    }
}

/// The joint-space functions against the recursion: M(q) qdd + bias(q, qd) is the joint
/// torques of (q, qd, qdd), bias and gravity torques are those at zero acceleration (and
/// velocity), M is symmetric, and forward dynamics inverts the joint torques.
fn check_joint_space(
    function: Function,
    rec: &dh_codegen::Recorded,
    all: &[(Function, dh_codegen::Recorded)],
    chain: &Chain,
    (q, qd, qdd): (&[f64], &[f64], &[f64]),
    pl: &[f64; 10],
) -> Result<(), TestCaseError> {
    let n = q.len();
    let with = function.with_payload();
    let zeros = vec![0.0; n];
    let reference = |qd: &[f64], qdd: &[f64]| match with {
        true => reference_with_payload(chain, q, qd, qdd, pl).joint_torques,
        false => reference(chain, q, qd, qdd).joint_torques,
    };
    let run = |f: Function, tau: &[f64]| {
        let (_, r) = all.iter().find(|(g, _)| *g == f).expect("recorded");
        r.evaluate_at(|input| match input {
            Input::Q(i) => q[i],
            Input::Qd(i) => qd[i],
            Input::Qdd(i) => qdd[i],
            Input::Payload(k) => pl[k],
            Input::Tau(i) => tau[i],
        })
    };
    let pick = |name: &str| Function {
        payload: with,
        ..Function::named(name).expect("a row of the API table")
    };
    let (mass, bias) = (pick("mass_matrix"), pick("bias_torques"));
    let tau = reference(qd, qdd);
    let m = run(mass, &tau);
    let b = run(bias, &tau);
    let _ = rec;
    match function.row.name {
        "mass_matrix" => {
            for i in 0..n {
                for j in 0..n {
                    prop_assert_eq!(m[i * n + j], m[j * n + i], "M not symmetric");
                }
            }
            let predicted: Vec<f64> = (0..n)
                .map(|i| b[i] + (0..n).map(|j| m[i * n + j] * qdd[j]).sum::<f64>())
                .collect();
            close(&predicted, &tau, "M qdd + bias")
        }
        "bias_torques" => close(&b, &reference(qd, &zeros), "bias torques"),
        "coriolis_torques" => {
            // C qd + g is the bias, compared at the bias's scale (C qd itself may be zero).
            let gravity = reference(&zeros, &zeros);
            let coriolis = run(function, &tau);
            let sum: Vec<f64> = coriolis.iter().zip(&gravity).map(|(c, g)| c + g).collect();
            close(
                &sum,
                &reference(qd, &zeros),
                "Coriolis plus gravity torques",
            )
        }
        "gravity_torques" => close(
            &run(function, &tau),
            &reference(&zeros, &zeros),
            "gravity torques",
        ),
        _ => {
            // M fd + bias = tau: the accelerations forward dynamics gives produce the torques.
            let fd = run(function, &tau);
            let produced: Vec<f64> = (0..n)
                .map(|i| b[i] + (0..n).map(|j| m[i * n + j] * fd[j]).sum::<f64>())
                .collect();
            let scale = tau.iter().fold(1e-9f64, |s, v| s.max(v.abs()));
            for (k, (p, t)) in produced.iter().zip(&tau).enumerate() {
                prop_assert!(
                    (p - t).abs() <= 1e-8 * scale,
                    "forward dynamics[{k}]: {p} vs {t}"
                );
            }
            Ok(())
        }
    }
}

proptest! {
    #![proptest_config(Config { cases: support::cases(50, 200), ..Config::default() })]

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

proptest! {
    #![proptest_config(Config { cases: support::cases(25, 100), ..Config::default() })]

    /// Both ways to M(q), the composite bodies and the unit accelerations, on the regrouped and
    /// the file's parameters, with a payload regrouped to any depth: M qdd plus the torques at
    /// zero acceleration is the recursion's torques of (q, qd, qdd).
    #[test]
    fn both_mass_matrix_methods_match_the_recursion(text in robot_file(), seed in any::<u64>()) {
        let robot = parse_robot("random.yaml", &text).map_err(|e| TestCaseError::fail(e.to_string()))?;
        let n = robot.dof();
        let payload = Payload::new(2.5, [0.05, -0.1, 0.2], [0.1, 0.12, 0.08, 0.004, -0.003, 0.002])
            .map_err(|e| TestCaseError::fail(e.to_string()))?;
        let pl = payload.parameters();
        for chain in [Chain::new(&robot), Chain::without_regrouping(&robot)] {
            for (q, qd, qdd) in random_states(seed, n) {
                let zeros = vec![0.0; n];
                // Bias and torques without and with the payload: the reference regroups none
                // of it, so they are the same whatever the depth.
                let plain = [&zeros, &qdd].map(|a| reference(&chain, &q, &qd, a).joint_torques);
                let carrying = [&zeros, &qdd]
                    .map(|a| reference_with_payload(&chain, &q, &qd, a, &pl).joint_torques);
                let depths = (0..=n.min(dh_codegen::record::PAYLOAD_DEPTHS)).map(Some);
                for depth in std::iter::once(None).chain(depths) {
                    let [bias, torques] = if depth.is_some() { &carrying } else { &plain };
                    for method in MassMatrixMethod::ALL {
                        let carried = depth.map(|depth| Carried { parameters: &pl, depth });
                        let m = joint_space::mass_matrix_by(method, &chain, &q, carried);
                        let predicted: Vec<f64> = (0..n)
                            .map(|i| bias[i] + (0..n).map(|j| m[i][j] * qdd[j]).sum::<f64>())
                            .collect();
                        close(&predicted, torques, &format!("{method:?}, payload {depth:?}: M qdd + bias"))?;
                    }
                }
            }
        }
    }
}
