//! The f64 reference against physics that does not use the recursion: statics, the gradient of
//! the potential energy, Newton-Euler for the whole robot from its momentum, and closed forms.

mod support;

use dh_codegen::{parse_robot, Robot};
use dh_model::{reference, Chain};
use proptest::prelude::*;
use proptest::test_runner::Config;
use support::physics::*;
use support::random_robot::robot_file;

fn robots_dir_files() -> Vec<Robot> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots");
    let mut robots: Vec<Robot> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let path = e.unwrap().path();
            parse_robot(
                &path.display().to_string(),
                &std::fs::read_to_string(&path).unwrap(),
            )
            .unwrap()
        })
        .collect();
    robots.sort_by(|a, b| a.name.cmp(&b.name));
    robots
}

fn assert_close(actual: &[f64], expected: &[f64], relative: f64, what: &str) {
    let scale = expected
        .iter()
        .chain(actual)
        .fold(1e-12f64, |m, v| m.max(v.abs()));
    for (k, (a, e)) in actual.iter().zip(expected).enumerate() {
        assert!(
            (a - e).abs() <= relative * scale,
            "{what}[{k}]: {a} vs {e} (scale {scale:e})"
        );
    }
    assert_eq!(actual.len(), expected.len(), "{what}: lengths");
}

/// q(t) = q0 + A sin(w t + phi), smooth and with every joint moving.
fn trajectory(n: usize, seed: f64) -> impl Fn(f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    move |t| {
        let mut q = Vec::new();
        let mut qd = Vec::new();
        let mut qdd = Vec::new();
        for i in 0..n {
            let k = (i as f64 + seed) % 5.0;
            let (q0, a, w, phi) = (
                0.3 * (1.7 * k).sin(),
                0.8 + 0.1 * (k % 3.0),
                1.0 + 0.37 * k,
                0.5 * k,
            );
            q.push(q0 + a * (w * t + phi).sin());
            qd.push(a * w * (w * t + phi).cos());
            qdd.push(-a * w * w * (w * t + phi).sin());
        }
        (q, qd, qdd)
    }
}

fn check_against_physics(robot: &Robot, seed: f64) {
    let chain = Chain::new(robot);
    let n = robot.dof();
    let path = trajectory(n, seed);
    let zeros = vec![0.0; n];
    for step in 0..4 {
        let t = 0.37 * step as f64 + 0.1 * seed;
        let (q, qd, qdd) = path(t);

        // At rest: total weight and sum r x m g, about the origin of {S}, in {S}.
        let at_rest = reference(&chain, &q, &zeros, &zeros);
        let (force, moment) = static_wrench(robot, &q);
        assert_close(
            at_rest.force.as_slice(),
            force.as_slice(),
            1e-11,
            "static force",
        );
        assert_close(
            at_rest.moment.as_slice(),
            moment.as_slice(),
            1e-11,
            "static moment",
        );

        // Static joint torques are the gradient of the potential energy.
        assert_close(
            &at_rest.joint_torques,
            &gravity_torques(robot, &q),
            1e-8,
            "gravity torques",
        );

        // Moving: the base wrench is weight minus the rate of change of momentum.
        let moving = reference(&chain, &q, &qd, &qdd);
        let (force, moment) = wrench_from_momentum(
            robot,
            &|s| {
                let (q, qd, _) = path(s);
                (q, qd)
            },
            t,
        );
        let wrench: Vec<f64> = moving
            .force
            .iter()
            .chain(moving.moment.iter())
            .copied()
            .collect();
        let expected: Vec<f64> = force.iter().chain(moment.iter()).copied().collect();
        assert_close(&wrench, &expected, 1e-8, "dynamic wrench");
    }
}

#[test]
fn robot_files_obey_physics() {
    for (i, robot) in robots_dir_files().iter().enumerate() {
        check_against_physics(robot, i as f64 + 0.5);
    }
}

proptest! {
    #![proptest_config(Config { cases: support::cases(20, 60), ..Config::default() })]
    #[test]
    fn random_robots_obey_physics(text in robot_file(), seed in 0.0..10.0f64) {
        let robot = parse_robot("random.yaml", &text).map_err(|e| TestCaseError::fail(e.to_string()))?;
        check_against_physics(&robot, seed);
    }
}

// Closed forms of planar arms: joints about z, links along x, gravity -g along y (in the plane).

const G: f64 = 9.81;

fn planar_arm(convention: &str, links: &[(f64, f64, f64, f64)]) -> Robot {
    // (mass, length, COM distance from the joint, inertia about the COM's z axis)
    let mut text = format!(
        "name: planar\nconvention: {convention}\ngravity: [0, {}, 0]\njoints:\n",
        -G
    );
    for (i, &(m, l, lc, izz)) in links.iter().enumerate() {
        let (a, com_x) = match convention {
            // Frame {i} at joint i; the next joint is a_i = l_i further along x.
            "modified" => (if i == 0 { 0.0 } else { links[i - 1].1 }, lc),
            // Frame {i} at the end of link i.
            _ => (l, lc - l),
        };
        text += &format!(
            "  - {{type: revolute, alpha: 0, a: {a:?}, d: 0, theta: 0, link: {{mass: {m:?}, com: [{com_x:?}, 0, 0], inertia: {{xx: {:?}, yy: {izz:?}, zz: {izz:?}}}}}}}\n",
            izz * 0.1
        );
    }
    parse_robot("planar.yaml", &text).unwrap()
}

#[test]
fn one_link_pendulum_closed_form() {
    let (m, l, lc, i) = (3.0, 0.8, 0.35, 0.12);
    for convention in ["modified", "standard"] {
        let chain = Chain::new(&planar_arm(convention, &[(m, l, lc, i)]));
        for &(q, qd, qdd) in &[(0.3, 0.0, 0.0), (1.1, -0.7, 2.0), (-2.0, 1.5, -0.4)] {
            let out = reference(&chain, &[q], &[qd], &[qdd]);
            let (s, c) = f64::sin_cos(q);
            let tau = (i + m * lc * lc) * qdd + m * G * lc * c;
            // COM acceleration; the robot pushes the base with m g - m a.
            let (ax, ay) = (lc * (-s * qdd - c * qd * qd), lc * (c * qdd - s * qd * qd));
            let force = [-m * ax, -m * G - m * ay, 0.0];
            let moment_z = -(i + m * lc * lc) * qdd - m * G * lc * c;
            assert_close(&out.joint_torques, &[tau], 1e-13, convention);
            assert_close(out.force.as_slice(), &force, 1e-13, convention);
            assert_close(&[out.moment.z], &[moment_z], 1e-13, convention);
        }
    }
}

#[test]
fn planar_two_link_closed_form() {
    let (m1, l1, lc1, i1) = (4.0, 0.9, 0.4, 0.3);
    let (m2, l2, lc2, i2) = (2.5, 0.7, 0.3, 0.1);
    for convention in ["modified", "standard"] {
        let chain = Chain::new(&planar_arm(
            convention,
            &[(m1, l1, lc1, i1), (m2, l2, lc2, i2)],
        ));
        for &(q, qd, qdd) in &[
            ([0.3, -0.5], [0.0, 0.0], [0.0, 0.0]),
            ([1.1, 0.4], [0.8, -1.2], [2.0, 0.5]),
            ([-2.0, 2.5], [-1.5, 0.3], [-0.4, 3.0]),
        ] {
            let out = reference(&chain, &q, &qd, &qdd);
            let (c2, s2) = (q[1].cos(), q[1].sin());
            let c1 = q[0].cos();
            let c12 = (q[0] + q[1]).cos();
            let m11 = m1 * lc1 * lc1 + i1 + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * c2) + i2;
            let m12 = m2 * (lc2 * lc2 + l1 * lc2 * c2) + i2;
            let m22 = m2 * lc2 * lc2 + i2;
            let h = m2 * l1 * lc2 * s2;
            let tau1 = m11 * qdd[0] + m12 * qdd[1] - h * (2.0 * qd[0] * qd[1] + qd[1] * qd[1])
                + (m1 * lc1 + m2 * l1) * G * c1
                + m2 * lc2 * G * c12;
            let tau2 = m12 * qdd[0] + m22 * qdd[1] + h * qd[0] * qd[0] + m2 * lc2 * G * c12;
            assert_close(&out.joint_torques, &[tau1, tau2], 1e-13, convention);
            // The base carries the whole arm: its moment about z is minus joint 1's torque.
            assert_close(&[out.moment.z], &[-tau1], 1e-13, convention);
        }
    }
}
