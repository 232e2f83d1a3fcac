//! The code `dh_robot!` generates for every file in `robots/`, against the f64 reference of
//! `dh-codegen` and against physics that does not use the recursion.

#[path = "../codegen/tests/support/physics.rs"]
mod physics;

use dh_codegen::newton_euler::{reference, Chain};
use dh_codegen::{parse_robot, Robot};
use dh_dynamics::{RobotDynamics, Wrench};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

dh_dynamics::dh_robot!("robots/kuka_kr1000.yaml");
dh_dynamics::dh_robot!("robots/franka_panda.yaml");
dh_dynamics::dh_robot!("robots/stanford_arm.yaml");

/// Every robot file is compiled above; a new file without a line here fails this test.
const COVERED: [&str; 3] = ["franka_panda.yaml", "kuka_kr1000.yaml", "stanford_arm.yaml"];

#[test]
fn every_robot_file_is_covered() {
    let mut files: Vec<String> = std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/robots"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|f| f.ends_with(".yaml"))
        .collect();
    files.sort();
    assert_eq!(files, COVERED);
}

fn load(file: &str) -> Robot {
    let path = format!("{}/robots/{file}", env!("CARGO_MANIFEST_DIR"));
    parse_robot(file, &std::fs::read_to_string(path).unwrap()).unwrap()
}

/// |a - b| <= tolerance * scale, the scale being the largest magnitude of that quantity.
fn assert_close(actual: &[f64], expected: &[f64], relative: f64, what: &str) {
    assert_eq!(actual.len(), expected.len());
    let scale = expected.iter().fold(1e-9f64, |m, v| m.max(v.abs()));
    for (k, (a, e)) in actual.iter().zip(expected).enumerate() {
        assert!(
            (a - e).abs() <= relative * scale,
            "{what}[{k}]: {a} vs {e}, scale {scale:e}"
        );
    }
}

fn wrench_parts(w: &Wrench) -> ([f64; 3], [f64; 3]) {
    (w.force.into(), w.torque.into())
}

fn random_state<const N: usize>(rng: &mut ChaCha8Rng) -> ([f64; N], [f64; N], [f64; N]) {
    (
        std::array::from_fn(|_| rng.random_range(-3.2..3.2)),
        std::array::from_fn(|_| rng.random_range(-2.0..2.0)),
        std::array::from_fn(|_| rng.random_range(-5.0..5.0)),
    )
}

fn check_against_reference<R: RobotDynamics<N>, const N: usize>(file: &str) {
    let robot = load(file);
    assert_eq!(R::NAME, robot.name);
    assert_eq!(R::TOTAL_MASS, robot.total_mass());
    let chain = Chain::new(&robot);
    let mut rng = ChaCha8Rng::seed_from_u64(0x5eed);
    for _ in 0..1000 {
        let (q, qd, qdd) = random_state::<N>(&mut rng);
        let expected = reference(&chain, &q, &qd, &qdd);
        let still = reference(&chain, &q, &[0.0; N], &[0.0; N]);

        let (force, torque) = wrench_parts(&R::base_wrench(&q, &qd, &qdd));
        assert_close(
            &force,
            expected.force.as_slice(),
            1e-12,
            "base_wrench force",
        );
        assert_close(
            &torque,
            expected.torque.as_slice(),
            1e-12,
            "base_wrench torque",
        );
        assert_close(
            &R::joint_torques(&q, &qd, &qdd),
            &expected.joint_torques,
            1e-12,
            "joint_torques",
        );
        let (force, torque) = wrench_parts(&R::gravity_wrench(&q));
        assert_close(
            &force,
            still.force.as_slice(),
            1e-12,
            "gravity_wrench force",
        );
        assert_close(
            &torque,
            still.torque.as_slice(),
            1e-12,
            "gravity_wrench torque",
        );

        let (wrench, torques) = R::base_wrench_and_joint_torques(&q, &qd, &qdd);
        assert_eq!(
            wrench,
            R::base_wrench(&q, &qd, &qdd),
            "one pass gives the same wrench"
        );
        assert_eq!(
            torques,
            R::joint_torques(&q, &qd, &qdd),
            "one pass gives the same torques"
        );
    }
}

#[test]
fn kuka_matches_reference() {
    check_against_reference::<KukaKr1000Titan, 6>("kuka_kr1000.yaml");
}

#[test]
fn panda_matches_reference() {
    check_against_reference::<FrankaPanda, 7>("franka_panda.yaml");
}

#[test]
fn stanford_matches_reference() {
    check_against_reference::<StanfordArm, 6>("stanford_arm.yaml");
}

/// Generated code checked directly against statics, the potential energy's gradient and the
/// momentum balance (no recursion involved on the expected side).
fn check_against_physics<R: RobotDynamics<N>, const N: usize>(file: &str) {
    let robot = load(file);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for _ in 0..20 {
        let (q, _, _) = random_state::<N>(&mut rng);
        let (force, torque) = wrench_parts(&R::gravity_wrench(&q));
        let (f, m) = physics::static_wrench(&robot, &q);
        assert_close(&force, f.as_slice(), 1e-11, "static force");
        assert_close(&torque, m.as_slice(), 1e-11, "static moment");
        let still = R::joint_torques(&q, &[0.0; N], &[0.0; N]);
        assert_close(
            &still,
            &physics::gravity_torques(&robot, &q),
            1e-8,
            "gravity torques",
        );
    }
    let path = |t: f64| -> ([f64; N], [f64; N], [f64; N]) {
        let w = |i: usize| 0.6 + 0.25 * i as f64;
        (
            std::array::from_fn(|i| 0.4 * (i as f64) + (w(i) * t).sin()),
            std::array::from_fn(|i| w(i) * (w(i) * t).cos()),
            std::array::from_fn(|i| -w(i) * w(i) * (w(i) * t).sin()),
        )
    };
    for step in 0..10 {
        let t = 0.31 * step as f64;
        let (q, qd, qdd) = path(t);
        let (force, torque) = wrench_parts(&R::base_wrench(&q, &qd, &qdd));
        let (f, m) = physics::wrench_from_momentum(
            &robot,
            &|s| {
                let (q, qd, _) = path(s);
                (q.to_vec(), qd.to_vec())
            },
            t,
        );
        assert_close(&force, f.as_slice(), 1e-8, "dynamic force");
        assert_close(&torque, m.as_slice(), 1e-8, "dynamic moment");
    }
}

#[test]
fn generated_code_obeys_physics() {
    check_against_physics::<KukaKr1000Titan, 6>("kuka_kr1000.yaml");
    check_against_physics::<FrankaPanda, 7>("franka_panda.yaml");
    check_against_physics::<StanfordArm, 6>("stanford_arm.yaml");
}

#[test]
fn kuka_at_rest_reads_its_weight() {
    // Spec: at rest under gravity [0, 0, -g] the sensor reads force [0, 0, -g * total mass].
    let w = KukaKr1000Titan::gravity_wrench(&[0.3, -0.2, 0.5, 0.1, 0.4, -0.6]);
    assert!(w.force[0].abs() < 1e-9 && w.force[1].abs() < 1e-9);
    assert!(
        (w.force[2] + 9.80665 * 4690.0).abs() < 1e-9,
        "{}",
        w.force[2]
    );
    assert_eq!(KukaKr1000Titan::DOF, 6);
    assert_eq!(
        KukaKr1000Titan::JOINT_NAMES,
        ["a1", "a2", "a3", "a4", "a5", "a6"]
    );
    assert_eq!(StanfordArm::JOINT_NAMES[2], "joint3");
}
