//! The code `dh_robot!` generates for every file in `robots/`, against the f64 reference of
//! `dh-codegen` and against physics that does not use the recursion.

mod support;
use support::Fixture;

#[path = "../codegen/tests/support/physics.rs"]
mod physics;

use dh_dynamics::{RobotDynamics, Wrench};
use dh_model::{parse_robot, reference, Chain, Robot};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

dh_dynamics::dh_robot!("robots/kuka_kr1000.yaml");
dh_dynamics::dh_robot!("robots/franka_panda.yaml");
dh_dynamics::dh_robot!("robots/stanford_arm.yaml");

// Seeded random robots (validation/make_random_robots.py): every convention, unit and joint type.
dh_dynamics::dh_robot!("tests/robots/random_robot_1.yaml");
dh_dynamics::dh_robot!("tests/robots/random_robot_2.yaml");
dh_dynamics::dh_robot!("tests/robots/random_robot_3.yaml");
dh_dynamics::dh_robot!("tests/robots/random_robot_4.yaml");
dh_dynamics::dh_robot!("tests/robots/random_robot_5.yaml");
dh_dynamics::dh_robot!("tests/robots/random_robot_6.yaml");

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
    (w.force.into(), w.moment.into())
}

fn random_state<const N: usize>(rng: &mut ChaCha8Rng) -> ([f64; N], [f64; N], [f64; N]) {
    (
        std::array::from_fn(|_| rng.random_range(-3.2..3.2)),
        std::array::from_fn(|_| rng.random_range(-2.0..2.0)),
        std::array::from_fn(|_| rng.random_range(-5.0..5.0)),
    )
}

fn check_against_reference<R: RobotDynamics<N> + Default, const N: usize>(file: &str) {
    let robot = load(file);
    assert_eq!(R::default().name(), robot.name);
    assert_eq!(R::default().total_mass(), robot.total_mass());
    let chain = Chain::new(&robot);
    let mut rng = ChaCha8Rng::seed_from_u64(0x5eed);
    for _ in 0..1000 {
        let (q, qd, qdd) = random_state::<N>(&mut rng);
        let expected = reference(&chain, &q, &qd, &qdd);
        let still = reference(&chain, &q, &[0.0; N], &[0.0; N]);

        let (force, torque) = wrench_parts(&R::default().base_wrench(&q, &qd, &qdd));
        assert_close(
            &force,
            expected.force.as_slice(),
            1e-12,
            "base_wrench force",
        );
        assert_close(
            &torque,
            expected.moment.as_slice(),
            1e-12,
            "base_wrench torque",
        );
        assert_close(
            &R::default().joint_torques(&q, &qd, &qdd),
            &expected.joint_torques,
            1e-12,
            "joint_torques",
        );
        let (force, torque) = wrench_parts(&R::default().gravity_wrench(&q));
        assert_close(
            &force,
            still.force.as_slice(),
            1e-12,
            "gravity_wrench force",
        );
        assert_close(
            &torque,
            still.moment.as_slice(),
            1e-12,
            "gravity_wrench torque",
        );

        let (wrench, torques) = R::default().base_wrench_and_joint_torques(&q, &qd, &qdd);
        assert_eq!(
            wrench,
            R::default().base_wrench(&q, &qd, &qdd),
            "one pass gives the same wrench"
        );
        assert_eq!(
            torques,
            R::default().joint_torques(&q, &qd, &qdd),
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
fn check_against_physics<R: RobotDynamics<N> + Default, const N: usize>(file: &str) {
    let robot = load(file);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for _ in 0..20 {
        let (q, _, _) = random_state::<N>(&mut rng);
        let (force, torque) = wrench_parts(&R::default().gravity_wrench(&q));
        let (f, m) = physics::static_wrench(&robot, &q);
        assert_close(&force, f.as_slice(), 1e-11, "static force");
        assert_close(&torque, m.as_slice(), 1e-11, "static moment");
        let still = R::default().joint_torques(&q, &[0.0; N], &[0.0; N]);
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
        let (force, torque) = wrench_parts(&R::default().base_wrench(&q, &qd, &qdd));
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

fn check_against_engines<R: RobotDynamics<N> + Default, const N: usize>(stem: &str) -> f64 {
    let fixture = Fixture::load(stem);
    assert!(
        fixture.rows.len() >= 1000,
        "{stem}: {} states",
        fixture.rows.len()
    );
    let names = |prefix: &str| {
        (1..=N)
            .map(move |i| format!("{prefix}{i}"))
            .collect::<Vec<_>>()
    };
    let mut worst: f64 = 0.0;
    for row in &fixture.rows {
        let q: [f64; N] = fixture.columns(row, names("q")).try_into().unwrap();
        let qd: [f64; N] = fixture.columns(row, names("qd")).try_into().unwrap();
        let qdd: [f64; N] = fixture.columns(row, names("qdd")).try_into().unwrap();
        let (wrench, tau) = R::default().base_wrench_and_joint_torques(&q, &qd, &qdd);
        let gravity = R::default().gravity_wrench(&q);
        for engine in ["pin", "mj"] {
            let col =
                |keys: &[&str]| fixture.columns(row, keys.iter().map(|k| format!("{engine}_{k}")));
            let pairs = [
                (
                    "force",
                    wrench.force.as_slice().to_vec(),
                    col(&["fx", "fy", "fz"]),
                ),
                (
                    "moment",
                    wrench.moment.as_slice().to_vec(),
                    col(&["tx", "ty", "tz"]),
                ),
                (
                    "gravity force",
                    gravity.force.as_slice().to_vec(),
                    col(&["gfx", "gfy", "gfz"]),
                ),
                (
                    "gravity moment",
                    gravity.moment.as_slice().to_vec(),
                    col(&["gtx", "gty", "gtz"]),
                ),
                (
                    "joint torques",
                    tau.to_vec(),
                    fixture.columns(row, names(&format!("{engine}_tau"))),
                ),
            ];
            for (what, ours, theirs) in pairs {
                let scale = theirs.iter().fold(1e-9f64, |m, v| m.max(v.abs()));
                for (a, b) in ours.iter().zip(&theirs) {
                    let error = (a - b).abs() / scale;
                    worst = worst.max(error);
                    assert!(
                        error <= 1e-9,
                        "{stem} {engine} {what}: {a} vs {b} ({error:e} of scale) at q={q:?}"
                    );
                }
            }
        }
    }
    worst
}

#[test]
fn generated_code_agrees_with_pinocchio_and_mujoco() {
    let worst = [
        (
            "kuka_kr1000",
            check_against_engines::<KukaKr1000Titan, 6>("kuka_kr1000"),
        ),
        (
            "franka_panda",
            check_against_engines::<FrankaPanda, 7>("franka_panda"),
        ),
        (
            "stanford_arm",
            check_against_engines::<StanfordArm, 6>("stanford_arm"),
        ),
    ];
    for (robot, error) in worst {
        println!("{robot}: largest difference {error:.2e} of scale");
    }
    assert_eq!(worst.len(), COVERED.len());
}

#[test]
fn random_robots_agree_with_pinocchio_and_mujoco() {
    let worst = [
        check_against_engines::<RandomRobot1, 1>("random/random_robot_1"),
        check_against_engines::<RandomRobot2, 2>("random/random_robot_2"),
        check_against_engines::<RandomRobot3, 3>("random/random_robot_3"),
        check_against_engines::<RandomRobot4, 5>("random/random_robot_4"),
        check_against_engines::<RandomRobot5, 8>("random/random_robot_5"),
        check_against_engines::<RandomRobot6, 12>("random/random_robot_6"),
    ];
    println!(
        "random robots: largest difference {:.2e} of scale",
        worst.iter().fold(0.0f64, |m, e| m.max(*e))
    );
    let files = std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/robots"))
        .unwrap()
        .count();
    assert_eq!(
        files,
        worst.len(),
        "every file in tests/robots is compiled and compared"
    );
}

#[test]
fn capsules_follow_independent_forward_kinematics() {
    let robot = load("kuka_kr1000.yaml");
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for _ in 0..200 {
        let (q, _, _) = random_state::<6>(&mut rng);
        let generated = KukaKr1000Titan::capsules(&q);
        let bodies = physics::bodies(&robot, &q);
        let rt = robot.sensor.rotation().transpose();
        for (i, (joint, body)) in robot.joints.iter().zip(&bodies).enumerate() {
            let capsule = joint.link.capsule.expect("every KUKA link has a capsule");
            let place = |p: nalgebra::Vector3<f64>| {
                let r = body.pose.fixed_view::<3, 3>(0, 0).into_owned();
                let o = body.pose.fixed_view::<3, 1>(0, 3).into_owned();
                rt * (o + r * p - robot.sensor.origin)
            };
            let got = generated[i].expect("generated capsule");
            assert_close(
                got.from.as_slice(),
                place(capsule.from).as_slice(),
                1e-12,
                "capsule from",
            );
            assert_close(
                got.to.as_slice(),
                place(capsule.to).as_slice(),
                1e-12,
                "capsule to",
            );
            assert_eq!(got.radius, capsule.radius);
        }
    }
    assert!(FrankaPanda::capsules(&[0.0; 7]).iter().all(Option::is_none));
}

/// `joint_axes` against the test's own forward kinematics (each convention's matrices taken
/// literally), and as the Jacobian: a payload's weight at the flange gives every joint
/// `lever(p) . (m g)` more static torque, by the recursion. The runtime model agrees.
fn check_joint_axes<R: RobotDynamics<N> + Default, const N: usize>(path: &str) {
    let robot = parse_robot(
        path,
        &std::fs::read_to_string(format!("{}/{path}", env!("CARGO_MANIFEST_DIR"))).unwrap(),
    )
    .unwrap();
    let runtime = dh_dynamics::RuntimeRobot::<N>::new(robot.clone()).unwrap();
    let rt = robot.sensor.rotation().transpose();
    let payload = dh_dynamics::Payload::new(40.0, [0.05, -0.03, 0.12], [0.0; 6]).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    for _ in 0..100 {
        let (q, _, _) = random_state::<N>(&mut rng);
        let axes = R::default().joint_axes(&q);
        let bodies = physics::bodies(&robot, &q);
        for (i, (axis, body)) in axes.iter().zip(&bodies).enumerate() {
            let what = format!("{path} joint {}", i + 1);
            assert_eq!(
                axis.revolute,
                robot.joints[i].kind == dh_model::JointKind::Revolute
            );
            let direction = rt * body.axis;
            assert_close(
                axis.direction.as_slice(),
                direction.as_slice(),
                1e-12,
                &what,
            );
            // Any point of the line will do.
            let apart = axis.point - rt * (body.axis_point - robot.sensor.origin);
            assert!(apart.cross(&direction).norm() < 1e-12, "{what}: {apart:?}");
            let other = runtime.joint_axes(&q)[i];
            assert_close(
                &[other.point.as_slice(), other.direction.as_slice()].concat(),
                &[axis.point.as_slice(), axis.direction.as_slice()].concat(),
                1e-12,
                &what,
            );
        }
        let flange = dh_model::kinematics::point_in_sensor_frame(&robot, &q, N, &payload.com());
        let weight = rt * robot.gravity * payload.mass();
        let carried = R::default().gravity_torques_with_payload(&q, &payload);
        let plain = R::default().gravity_torques(&q);
        let added: Vec<f64> = (0..N).map(|i| carried[i] - plain[i]).collect();
        // The joints hold the weight: their torque is the opposite of what it exerts.
        let expected: Vec<f64> = axes
            .iter()
            .map(|a| -a.lever(&flange).dot(&weight))
            .collect();
        assert_close(&added, &expected, 1e-10, &format!("{path} payload torques"));
    }
}

#[test]
fn joint_axes_follow_independent_kinematics_and_give_the_jacobian() {
    check_joint_axes::<KukaKr1000Titan, 6>("robots/kuka_kr1000.yaml");
    check_joint_axes::<FrankaPanda, 7>("robots/franka_panda.yaml");
    check_joint_axes::<StanfordArm, 6>("robots/stanford_arm.yaml");
    check_joint_axes::<RandomRobot1, 1>("tests/robots/random_robot_1.yaml");
    check_joint_axes::<RandomRobot2, 2>("tests/robots/random_robot_2.yaml");
    check_joint_axes::<RandomRobot3, 3>("tests/robots/random_robot_3.yaml");
    check_joint_axes::<RandomRobot4, 5>("tests/robots/random_robot_4.yaml");
    check_joint_axes::<RandomRobot5, 8>("tests/robots/random_robot_5.yaml");
    check_joint_axes::<RandomRobot6, 12>("tests/robots/random_robot_6.yaml");
}
