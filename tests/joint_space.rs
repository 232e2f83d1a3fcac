//! The generated joint-space functions against the recursion they come from, a
//! runtime model's (composite bodies) and the trait's defaults (loops over `joint_torques`,
//! what robots beyond the straight-line limit use): M qdd + bias = joint torques, M symmetric
//! positive definite, forward dynamics inverts the joint torques, with and without a payload.
//! Pinocchio's crba, nle and aba are compared in the fixtures' test.

use dh_dynamics::{Payload, RobotDynamics, RuntimeRobot};

/// Only the trait's required methods, from a runtime model: its joint-space functions are the
/// trait's defaults.
struct TraitDefaults<'a, const N: usize>(&'a RuntimeRobot<N>);

/// Forwards the API table's rows that have no default to the runtime model.
macro_rules! required_methods {
    ($({
        name: $name:ident,
        with_payload: $with_payload:tt,
        inputs: $inputs:tt,
        output: $output:tt,
        kind: $kind:ident,
        variants: $variants:tt,
        default: $default:tt,
        doc: $doc:literal,
    })*) => {
        impl<const N: usize> RobotDynamics<N> for TraitDefaults<'_, N> {
            fn name(&self) -> &str {
                self.0.name()
            }
            fn joint_names(&self) -> [&str; N] {
                self.0.joint_names()
            }
            fn total_mass(&self) -> f64 {
                self.0.total_mass()
            }
            $(required_methods!(@row $name $with_payload $inputs $output $default);)*
        }
    };
    (@row $name:ident $with_payload:tt $inputs:tt $output:tt [$default:ident]) => {};
    (@row $name:ident $with_payload:tt [$($input:ident),*] $output:tt []) => {
        fn $name(&self, $($input: &[f64; N]),*) -> dh_core::__api_output_type!($output, N) {
            self.0.$name($($input),*)
        }
        required_methods!(@payload $with_payload [$($input),*] $output);
    };
    (@payload [] $($rest:tt)*) => {};
    (@payload [$with_payload:ident] [$($input:ident),*] $output:tt) => {
        fn $with_payload(
            &self,
            $($input: &[f64; N],)*
            payload: &Payload,
        ) -> dh_core::__api_output_type!($output, N) {
            self.0.$with_payload($($input,)* payload)
        }
    };
}

dh_core::robot_api!(required_methods);

dh_dynamics::dh_robot!("robots/kuka_kr1000.yaml");
dh_dynamics::dh_robot!("robots/franka_panda.yaml");
dh_dynamics::dh_robot!("robots/stanford_arm.yaml");

fn state<const N: usize>(k: usize) -> ([f64; N], [f64; N], [f64; N]) {
    let x = |i: usize, scale: f64| scale * ((7 * i + 3 * k) as f64 * 0.37 + 0.1).sin();
    (
        std::array::from_fn(|i| x(i, 2.5)),
        std::array::from_fn(|i| x(i + 11, 1.5)),
        std::array::from_fn(|i| x(i + 23, 4.0)),
    )
}

fn close(a: &[f64], b: &[f64], relative: f64, what: &str) {
    let scale = b.iter().fold(1e-9f64, |m, v| m.max(v.abs()));
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= relative * scale,
            "{what}[{k}]: {x} vs {y} (scale {scale})"
        );
    }
}

fn check<R: RobotDynamics<N> + Default, const N: usize>(file: &str) {
    let r = R::default();
    let runtime = RuntimeRobot::<N>::new(dh_dynamics::Robot::from_path(file).unwrap()).unwrap();
    let payload = Payload::new(
        3.0,
        [0.02, -0.03, 0.08],
        [0.02, 0.03, 0.025, 0.001, -0.002, 0.0015],
    )
    .unwrap();
    for k in 0..40 {
        let (q, qd, qdd) = state::<N>(k);
        for carried in [None, Some(&payload)] {
            let (m, bias, gravity, tau) = match carried {
                None => (
                    r.mass_matrix(&q),
                    r.bias_torques(&q, &qd),
                    r.gravity_torques(&q),
                    r.joint_torques(&q, &qd, &qdd),
                ),
                Some(p) => (
                    r.mass_matrix_with_payload(&q, p),
                    r.bias_torques_with_payload(&q, &qd, p),
                    r.gravity_torques_with_payload(&q, p),
                    r.joint_torques_with_payload(&q, &qd, &qdd, p),
                ),
            };
            let what = format!(
                "{file} {}",
                if carried.is_some() {
                    "with payload"
                } else {
                    ""
                }
            );
            // Symmetric, and positive definite: every leading minor's LDL pivot is positive.
            let mx = nalgebra::SMatrix::<f64, N, N>::from_fn(|i, j| m[i][j]);
            assert_eq!(mx, mx.transpose(), "{what}: M not symmetric");
            assert!(mx.cholesky().is_some(), "{what}: M not positive definite");
            // M qdd + bias is the recursion's torques.
            let predicted: Vec<f64> = (0..N)
                .map(|i| bias[i] + (0..N).map(|j| m[i][j] * qdd[j]).sum::<f64>())
                .collect();
            close(&predicted, &tau, 1e-12, &format!("{what}: M qdd + bias"));
            close(
                &gravity,
                &match carried {
                    None => r.joint_torques(&q, &[0.0; N], &[0.0; N]),
                    Some(p) => r.joint_torques_with_payload(&q, &[0.0; N], &[0.0; N], p),
                },
                1e-12,
                &format!("{what}: gravity torques"),
            );
            // Coriolis and centrifugal torques are the bias torques less gravity's, from
            // this model, the runtime model and the trait's defaults.
            let defaults = TraitDefaults(&runtime);
            let models: [(&dyn RobotDynamics<N>, &str); 3] = [
                (&r, "generated"),
                (&runtime, "runtime"),
                (&defaults, "trait defaults"),
            ];
            let expected: Vec<f64> = (0..N).map(|i| bias[i] - gravity[i]).collect();
            for (model, name) in models {
                let coriolis = match carried {
                    None => model.coriolis_torques(&q, &qd),
                    Some(p) => model.coriolis_torques_with_payload(&q, &qd, p),
                };
                close(
                    &coriolis,
                    &expected,
                    1e-12,
                    &format!("{what}: {name} Coriolis torques"),
                );
            }
            // Forward dynamics gives back the accelerations.
            let fd = match carried {
                None => r.forward_dynamics(&q, &qd, &tau),
                Some(p) => r.forward_dynamics_with_payload(&q, &qd, &tau, p),
            };
            close(&fd, &qdd, 1e-9, &format!("{what}: forward dynamics"));
            // A runtime model and the trait's defaults agree with the straight-line code.
            let others: [(&dyn RobotDynamics<N>, &str); 2] =
                [(&runtime, "runtime"), (&defaults, "trait defaults")];
            for (other, name) in others {
                let (m_other, fd_other) = match carried {
                    None => (other.mass_matrix(&q), other.forward_dynamics(&q, &qd, &tau)),
                    Some(p) => (
                        other.mass_matrix_with_payload(&q, p),
                        other.forward_dynamics_with_payload(&q, &qd, &tau, p),
                    ),
                };
                close(
                    m.as_flattened(),
                    m_other.as_flattened(),
                    1e-9,
                    &format!("{what}: M vs {name}"),
                );
                close(
                    &fd,
                    &fd_other,
                    1e-8,
                    &format!("{what}: forward dynamics vs {name}"),
                );
            }
        }
    }
}

#[test]
fn joint_space_functions_agree_with_the_recursion() {
    check::<KukaKr1000Titan, 6>("robots/kuka_kr1000.yaml");
    check::<FrankaPanda, 7>("robots/franka_panda.yaml");
    check::<StanfordArm, 6>("robots/stanford_arm.yaml");
}

/// A hand-derived case: a single revolute joint about a vertical axis carrying a point mass at
/// radius r has M = I_zz + m r^2 and no gravity torque.
#[test]
fn one_link_by_hand() {
    let text = "name: turntable\nconvention: modified\nunits: {length: m, angle: rad, inertia: kg*m^2}\njoints:\n  - type: revolute\n    alpha: 0\n    a: 0\n    d: 0\n    theta: 0\n    link:\n      mass: 2.0\n      com: [0.5, 0, 0]\n      inertia: {xx: 0.1, yy: 0.2, zz: 0.3}\n";
    let robot = RuntimeRobot::<1>::new(text.parse::<dh_dynamics::Robot>().unwrap()).unwrap();
    let m = robot.mass_matrix(&[0.7]);
    assert!((m[0][0] - (0.3 + 2.0 * 0.25)).abs() < 1e-15);
    assert!(robot.gravity_torques(&[0.7])[0].abs() < 1e-12);
    let qdd = robot.forward_dynamics(&[0.7], &[3.0], &[1.6]);
    assert!((qdd[0] - 1.6 / 0.8).abs() < 1e-12);
}

mod support;
use support::Fixture;

/// Every joint-space function against Pinocchio (`crba`, `nonLinearEffects`,
/// `computeGeneralizedGravity`, `aba`) and MuJoCo (`mj_fullM`, `qfrc_bias`, `qacc`), without and
/// with each row's payload: at most 1e-9 of each quantity's scale over the file. The Coriolis
/// torques are compared with each engine's nonlinear effects less its gravity.
fn against_engines<R: RobotDynamics<N> + Default, const N: usize>(stem: &str) -> f64 {
    let r = R::default();
    let fixture = Fixture::load(&format!("joint_space/{stem}"));
    let names = |prefix: &str| {
        (1..=N)
            .map(move |i| format!("{prefix}{i}"))
            .collect::<Vec<_>>()
    };
    let matrix = |prefix: &str| {
        (1..=N)
            .flat_map(|i| (1..=N).map(move |j| (i, j)))
            .map(|(i, j)| format!("{prefix}M_{i}_{j}"))
            .collect::<Vec<_>>()
    };
    // (what, ours, theirs) over the file, per engine and payload.
    let mut groups: std::collections::BTreeMap<String, Vec<(f64, f64)>> = Default::default();
    for row in &fixture.rows {
        let q: [f64; N] = fixture.columns(row, names("q")).try_into().unwrap();
        let qd: [f64; N] = fixture.columns(row, names("qd")).try_into().unwrap();
        let tau: [f64; N] = fixture.columns(row, names("tau")).try_into().unwrap();
        let pl_names = [
            "m", "cx", "cy", "cz", "ixx", "iyy", "izz", "ixy", "ixz", "iyz",
        ];
        let v = fixture.columns(row, pl_names.iter().map(|k| format!("pl_{k}")));
        let payload = Payload::new(
            v[0],
            [v[1], v[2], v[3]],
            [v[4], v[5], v[6], v[7], v[8], v[9]],
        )
        .unwrap();
        for (carrying, suffix) in [(false, ""), (true, "p")] {
            let (m, nle, g, fd, coriolis) = match carrying {
                false => (
                    r.mass_matrix(&q),
                    r.bias_torques(&q, &qd),
                    r.gravity_torques(&q),
                    r.forward_dynamics(&q, &qd, &tau),
                    r.coriolis_torques(&q, &qd),
                ),
                true => (
                    r.mass_matrix_with_payload(&q, &payload),
                    r.bias_torques_with_payload(&q, &qd, &payload),
                    r.gravity_torques_with_payload(&q, &payload),
                    r.forward_dynamics_with_payload(&q, &qd, &tau, &payload),
                    r.coriolis_torques_with_payload(&q, &qd, &payload),
                ),
            };
            for engine in ["pin", "mj"] {
                let prefix = format!("{engine}{suffix}_");
                let mut add = |what: &str, ours: &[f64], theirs: Vec<f64>| {
                    groups
                        .entry(format!("{prefix}{what}"))
                        .or_default()
                        .extend(ours.iter().copied().zip(theirs));
                };
                add("M", m.as_flattened(), fixture.columns(row, matrix(&prefix)));
                add(
                    "nle",
                    &nle,
                    fixture.columns(row, names(&format!("{prefix}nle"))),
                );
                add("g", &g, fixture.columns(row, names(&format!("{prefix}g"))));
                add(
                    "aba",
                    &fd,
                    fixture.columns(row, names(&format!("{prefix}aba"))),
                );
                let their_nle = fixture.columns(row, names(&format!("{prefix}nle")));
                let their_g = fixture.columns(row, names(&format!("{prefix}g")));
                let their_coriolis = their_nle.iter().zip(&their_g).map(|(n, g)| n - g);
                add("coriolis", &coriolis, their_coriolis.collect());
            }
        }
    }
    let mut worst = 0.0f64;
    for (what, values) in &groups {
        let scale = values.iter().fold(1e-9f64, |m, v| m.max(v.1.abs()));
        for (a, b) in values {
            let error = (a - b).abs() / scale;
            assert!(
                error <= 1e-9,
                "{stem} {what}: {a} vs {b} ({error:e} of scale {scale:e})"
            );
            worst = worst.max(error);
        }
    }
    worst
}

#[test]
fn joint_space_agrees_with_pinocchio_and_mujoco() {
    for (robot, worst) in [
        (
            "kuka_kr1000",
            against_engines::<KukaKr1000Titan, 6>("kuka_kr1000"),
        ),
        (
            "franka_panda",
            against_engines::<FrankaPanda, 7>("franka_panda"),
        ),
        (
            "stanford_arm",
            against_engines::<StanfordArm, 6>("stanford_arm"),
        ),
    ] {
        println!("{robot}: joint-space functions within {worst:.2e} of scale of both engines");
    }
}
