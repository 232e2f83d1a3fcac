//! The generated kinematics (`forward_kinematics`, `flange_pose`, `flange_jacobian`,
//! `flange_jacobian_dot_qd`) and the trait's `jacobian_at`, against Pinocchio's and MuJoCo's
//! (`validation/make_kinematics_fixtures.py`): generated code and the runtime model, on the
//! bundled robots, the random chains (both conventions, prismatic joints), robots with a tool
//! frame and URDF chains whose tip link is the flange; and as derivatives of each other, by
//! central differences at random states.

mod support;
use support::Fixture;

use dh_dynamics::model::urdf::{parse_urdf, JointPosition, UrdfOptions};
use dh_dynamics::{Pose, RobotDynamics, RuntimeRobot};
use dh_model::Robot;
use proptest::prelude::*;

dh_dynamics::dh_robot!("robots/kuka_kr1000.yaml");
dh_dynamics::dh_robot!("robots/franka_panda.yaml");
dh_dynamics::dh_robot!("robots/stanford_arm.yaml");
dh_dynamics::dh_robot!("tests/robots/random_robot_1.yaml");
dh_dynamics::dh_robot!("tests/robots/random_robot_2.yaml");
dh_dynamics::dh_robot!("tests/robots/random_robot_3.yaml");
dh_dynamics::dh_robot!("tests/robots/random_robot_4.yaml");
dh_dynamics::dh_robot!("tests/robots/random_robot_5.yaml");
dh_dynamics::dh_robot!("tests/robots/random_robot_6.yaml");
dh_dynamics::dh_robot!("tests/tool_robots/franka_panda_tcp.yaml");
dh_dynamics::dh_robot!("tests/tool_robots/stanford_arm_tool.yaml");
dh_dynamics::dh_robot!("tests/urdf_robots/panda_from_urdf.yaml");

/// At most this far from each engine, relative to each quantity's largest magnitude over the
/// fixture.
const TOLERANCE: f64 = 1e-9;
/// The least scale: a quantity that is zero over a whole fixture (the acceleration bias of the
/// random chain whose two joints' axes are parallel, where the engines' rounding leaves 5e-17)
/// is compared within 1e-15 absolutely.
const LEAST_SCALE: f64 = 1e-6;

/// The quantities compared, in the order [`values`] gives them.
const QUANTITIES: [&str; 5] = [
    "forward_kinematics",
    "flange_pose",
    "flange_jacobian",
    "jacobian_at",
    "flange_jacobian_dot_qd",
];

/// `[R | o]` row by row, the fixtures' order (`r11 r12 r13 ox r21 ...` is not theirs: they
/// write the rotation row by row, then the origin).
fn pose_values(pose: &Pose) -> Vec<f64> {
    let mut v: Vec<f64> = pose.rotation_rows().concat();
    v.extend(pose.origin_array());
    v
}

/// Our values of each quantity at one state (`None` where the fixture has none).
fn values<R: RobotDynamics<N>, const N: usize>(
    robot: &R,
    q: &[f64],
    qd: &[f64],
    point: Option<(usize, [f64; 3])>,
) -> [Option<Vec<f64>>; 5] {
    let q: [f64; N] = q.try_into().unwrap();
    let qd: [f64; N] = qd.try_into().unwrap();
    let frames = robot.forward_kinematics(&q);
    let jacobian_at = point.map(|(link, p)| robot.jacobian_at(&q, link, &p).unwrap().concat());
    [
        point.map(|_| frames.iter().flat_map(pose_values).collect()),
        Some(pose_values(&robot.flange_pose(&q))),
        Some(robot.flange_jacobian(&q).concat()),
        jacobian_at,
        Some(robot.flange_jacobian_dot_qd(&q, &qd).to_vec()),
    ]
}

/// The fixture's columns of each quantity for `engine` (`pin`, `mj`).
fn reference(
    fixture: &Fixture,
    row: &[f64],
    engine: &str,
    n: usize,
    robot_file: bool,
) -> [Option<Vec<f64>>; 5] {
    let pose = |label: String| -> Vec<String> {
        let rotation = (1..=3).flat_map(|r| (1..=3).map(move |c| (r, c)));
        (rotation.map(|(r, c)| format!("{label}_r{r}{c}")))
            .chain(["x", "y", "z"].map(|x| format!("{label}_o{x}")))
            .collect()
    };
    let matrix = |label: &str| -> Vec<String> {
        (1..=6)
            .flat_map(|r| (1..=n).map(move |c| format!("{engine}_{label}{r}_{c}")))
            .collect()
    };
    let frames = (1..=n).flat_map(|i| pose(format!("{engine}_f{i}")));
    let columns = |names: Vec<String>| Some(fixture.columns(row, names));
    [
        robot_file.then(|| fixture.columns(row, frames.collect::<Vec<_>>())),
        columns(pose(format!("{engine}_flange"))),
        columns(matrix("J")),
        robot_file.then(|| fixture.columns(row, matrix("P"))),
        columns((1..=6).map(|k| format!("{engine}_a{k}")).collect()),
    ]
}

/// The largest difference of each quantity from each engine over the fixture, relative to the
/// quantity's largest magnitude there; panics beyond [`TOLERANCE`].
fn compare<R: RobotDynamics<N>, const N: usize>(
    name: &str,
    robot: &R,
    fixture: &str,
    robot_file: bool,
) -> [f64; 5] {
    let fixture = Fixture::load(fixture);
    let names = |prefix: &str| (1..=N).map(|i| format!("{prefix}{i}")).collect::<Vec<_>>();
    let engines: Vec<&str> = ["pin", "mj"]
        .into_iter()
        .filter(|e| {
            fixture
                .header
                .iter()
                .any(|h| h.starts_with(&format!("{e}_")))
        })
        .collect();
    let mut worst = [0.0f64; 5];
    for engine in engines {
        let mut ours: Vec<[Option<Vec<f64>>; 5]> = Vec::new();
        let mut theirs: Vec<[Option<Vec<f64>>; 5]> = Vec::new();
        for row in &fixture.rows {
            let (q, qd) = (
                fixture.columns(row, names("q")),
                fixture.columns(row, names("qd")),
            );
            let point = robot_file.then(|| {
                let p = fixture.columns(row, ["point_x", "point_y", "point_z"].map(String::from));
                let link = fixture.columns(row, ["point_link".to_owned()])[0] as usize;
                (link, [p[0], p[1], p[2]])
            });
            ours.push(values(robot, &q, &qd, point));
            theirs.push(reference(&fixture, row, engine, N, robot_file));
        }
        for (k, quantity) in QUANTITIES.iter().enumerate() {
            let pairs: Vec<(&Vec<f64>, &Vec<f64>)> = (ours.iter().zip(&theirs))
                .filter_map(|(a, b)| Some((a[k].as_ref()?, b[k].as_ref()?)))
                .collect();
            let scale =
                (pairs.iter().flat_map(|(_, b)| b.iter())).fold(LEAST_SCALE, |m, v| m.max(v.abs()));
            let error = (pairs.iter())
                .flat_map(|(a, b)| a.iter().zip(b.iter()).map(|(x, y)| (x - y).abs()))
                .fold(0.0f64, f64::max)
                / scale;
            assert!(
                error <= TOLERANCE,
                "{name}, {quantity} against {engine}: {error:e} of scale"
            );
            worst[k] = worst[k].max(error);
        }
    }
    worst
}

fn load(file: &str) -> Robot {
    Robot::from_path(format!("{}/{file}", env!("CARGO_MANIFEST_DIR")))
        .unwrap_or_else(|e| panic!("{e}"))
}

/// `compare` for the generated type and for the runtime model of the same file.
fn both<R: RobotDynamics<N>, const N: usize>(generated: R, file: &str, fixture: &str) -> [f64; 5] {
    let runtime = RuntimeRobot::<N>::new(load(file)).unwrap();
    let a = compare(file, &generated, fixture, true);
    let b = compare(&format!("{file} (runtime)"), &runtime, fixture, true);
    std::array::from_fn(|k| a[k].max(b[k]))
}

fn report(what: &str, worst: &[f64; 5]) {
    let parts: Vec<String> = (QUANTITIES.iter().zip(worst))
        .map(|(q, e)| format!("{q} {e:.1e}"))
        .collect();
    println!(
        "{what}: largest difference from Pinocchio and MuJoCo, of scale: {}",
        parts.join(", ")
    );
}

fn merge(into: &mut [f64; 5], more: [f64; 5]) {
    for (a, b) in into.iter_mut().zip(more) {
        *a = a.max(b);
    }
}

#[test]
fn robot_files_against_pinocchio_and_mujoco() {
    let mut worst = [0.0; 5];
    merge(
        &mut worst,
        both(
            KukaKr1000Titan,
            "robots/kuka_kr1000.yaml",
            "kinematics/kuka_kr1000",
        ),
    );
    merge(
        &mut worst,
        both(
            FrankaPanda,
            "robots/franka_panda.yaml",
            "kinematics/franka_panda",
        ),
    );
    merge(
        &mut worst,
        both(
            StanfordArm,
            "robots/stanford_arm.yaml",
            "kinematics/stanford_arm",
        ),
    );
    report("bundled robots", &worst);
    let mut random = [0.0; 5];
    let r = |i: usize| {
        (
            format!("tests/robots/random_robot_{i}.yaml"),
            format!("kinematics/random/random_robot_{i}"),
        )
    };
    merge(&mut random, both(RandomRobot1, &r(1).0, &r(1).1));
    merge(&mut random, both(RandomRobot2, &r(2).0, &r(2).1));
    merge(&mut random, both(RandomRobot3, &r(3).0, &r(3).1));
    merge(&mut random, both(RandomRobot4, &r(4).0, &r(4).1));
    merge(&mut random, both(RandomRobot5, &r(5).0, &r(5).1));
    merge(&mut random, both(RandomRobot6, &r(6).0, &r(6).1));
    report("random chains", &random);
    let mut tool = [0.0; 5];
    let t = |stem: &str| {
        (
            format!("tests/tool_robots/{stem}.yaml"),
            format!("kinematics/tool/{stem}"),
        )
    };
    merge(
        &mut tool,
        both(
            FrankaPandaTcp,
            &t("franka_panda_tcp").0,
            &t("franka_panda_tcp").1,
        ),
    );
    merge(
        &mut tool,
        both(
            StanfordArmTool,
            &t("stanford_arm_tool").0,
            &t("stanford_arm_tool").1,
        ),
    );
    report("robots with a tool frame", &tool);
}

/// A URDF chain of `validation/fixtures/urdf/index.json`, converted with its tip and locked
/// joints as `dh convert --tip` does.
fn urdf_robot(stem: &str) -> Robot {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/validation/fixtures/urdf/index.json"
    );
    let index: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let entry = &index[stem];
    let file = entry["urdf"].as_str().unwrap();
    let text = std::fs::read_to_string(format!("{}/{file}", env!("CARGO_MANIFEST_DIR"))).unwrap();
    let locked = (entry["locked"].as_array().unwrap().iter())
        .map(|j| (j.as_str().unwrap().to_owned(), JointPosition::ZERO))
        .collect();
    let options = UrdfOptions {
        tip: Some(entry["tip"].as_str().unwrap().to_owned()),
        locked,
        // `2dof_planar` makes no type name: named as a robot file referring to it would.
        name: Some(stem.to_owned()),
        ..UrdfOptions::default()
    };
    parse_urdf(file, &text, &options)
        .unwrap_or_else(|e| panic!("{e}"))
        .robot
}

/// The runtime model of a URDF chain against its fixture.
fn urdf_runtime<const N: usize>(stem: &str) -> [f64; 5] {
    let runtime = RuntimeRobot::<N>::new(urdf_robot(stem)).unwrap_or_else(|e| panic!("{e}"));
    compare(stem, &runtime, &format!("kinematics/urdf/{stem}"), false)
}

/// The flange is the tip link's frame (`--tip`, the robot's `tool`), {S} the root link's.
#[test]
fn urdf_tips_against_pinocchio_and_mujoco() {
    let mut worst = [0.0; 5];
    merge(&mut worst, urdf_runtime::<6>("ur5_robot"));
    merge(&mut worst, urdf_runtime::<7>("panda"));
    merge(&mut worst, urdf_runtime::<6>("kinova"));
    merge(&mut worst, urdf_runtime::<2>("double_pendulum_continuous"));
    merge(&mut worst, urdf_runtime::<6>("skew_chain"));
    merge(&mut worst, urdf_runtime::<5>("gantry_wrist"));
    // The generated code of a robot file that refers to the Panda's URDF with its tip.
    merge(
        &mut worst,
        compare(
            "panda_from_urdf",
            &PandaFromUrdf,
            "kinematics/urdf/panda",
            false,
        ),
    );
    report("URDF chains (flange = tip link)", &worst);
    // {N} sits on the last joint's line nearest the tip, so the tip's offset is a turn here
    // (the tool robot files give one with an offset too).
    assert!(!urdf_robot("kinova").tool.is_identity());
    assert!(!urdf_robot("skew_chain").tool.is_identity());
}

/// The twist `J qd` against the central difference of the pose along q + qd t: the origin's
/// rate, and the angular velocity from dR/dt = skew(w) R.
fn twist_from_poses(before: &Pose, after: &Pose, at: &Pose, h: f64) -> [f64; 6] {
    let v = (after.origin - before.origin) / (2.0 * h);
    let w = (after.rotation - before.rotation) / (2.0 * h) * at.rotation.transpose();
    [
        v.x,
        v.y,
        v.z,
        (w[(2, 1)] - w[(1, 2)]) / 2.0,
        (w[(0, 2)] - w[(2, 0)]) / 2.0,
        (w[(1, 0)] - w[(0, 1)]) / 2.0,
    ]
}

fn along<const N: usize>(q: &[f64; N], qd: &[f64; N], t: f64) -> [f64; N] {
    std::array::from_fn(|i| q[i] + qd[i] * t)
}

fn close(a: &[f64], b: &[f64], tolerance: f64) -> Result<(), TestCaseError> {
    let scale = b.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    let error = a
        .iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
        / scale;
    prop_assert!(error <= tolerance, "{a:?}\n{b:?}\n{error:e}");
    Ok(())
}

/// Central differences with h = 1e-6: their error is h^2 / 6 of the third derivative and 1e-16
/// / h of rounding, about 1e-10 of the scale here.
const H: f64 = 1e-6;
const DIFFERENCES: f64 = 1e-7;

fn derivative_checks<R: RobotDynamics<N>, const N: usize>(
    robot: &R,
    q: [f64; N],
    qd: [f64; N],
) -> Result<(), TestCaseError> {
    let (before, after) = (along(&q, &qd, -H), along(&q, &qd, H));
    // The flange's Jacobian is its pose's derivative.
    let j = robot.flange_jacobian(&q);
    let twist: Vec<f64> = j
        .iter()
        .map(|row| row.iter().zip(&qd).map(|(a, b)| a * b).sum())
        .collect();
    let expected = twist_from_poses(
        &robot.flange_pose(&before),
        &robot.flange_pose(&after),
        &robot.flange_pose(&q),
        H,
    );
    close(&twist, &expected, DIFFERENCES)?;
    // A point of every link: jacobian_at is the derivative of forward_kinematics's point.
    let point = [0.3, -0.2, 0.1];
    for link in 0..N {
        let j = robot.jacobian_at(&q, link, &point).unwrap();
        let twist: Vec<f64> = j
            .iter()
            .map(|row| row.iter().zip(&qd).map(|(a, b)| a * b).sum())
            .collect();
        let frame = |q: &[f64; N]| {
            let f = robot.forward_kinematics(q)[link];
            Pose::new(f.rotation, f.act(&point.into()))
        };
        let expected = twist_from_poses(&frame(&before), &frame(&after), &frame(&q), H);
        close(&twist, &expected, DIFFERENCES)?;
    }
    // dJ/dt qd is the Jacobian's derivative along qd, times qd.
    let (j0, j1) = (
        robot.flange_jacobian(&before),
        robot.flange_jacobian(&after),
    );
    let rate: Vec<f64> = (0..6)
        .map(|r| {
            (0..N)
                .map(|c| (j1[r][c] - j0[r][c]) / (2.0 * H) * qd[c])
                .sum()
        })
        .collect();
    close(&robot.flange_jacobian_dot_qd(&q, &qd), &rate, DIFFERENCES)?;
    // At the flange, jacobian_at is flange_jacobian.
    let tool = robot.forward_kinematics(&q)[N - 1].inverse() * robot.flange_pose(&q);
    let at_flange = robot.jacobian_at(&q, N - 1, &tool.origin_array()).unwrap();
    close(&at_flange.concat(), &j.concat(), 1e-12)?;
    Ok(())
}

fn joint_state<const N: usize>() -> impl Strategy<Value = ([f64; N], [f64; N])> {
    (
        proptest::array::uniform(-3.0f64..3.0),
        proptest::array::uniform(-2.0f64..2.0),
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn kuka_derivatives((q, qd) in joint_state::<6>()) {
        derivative_checks(&KukaKr1000Titan, q, qd)?;
    }

    /// Standard D-H, a prismatic joint, an oblique tool.
    #[test]
    fn stanford_with_tool_derivatives((q, qd) in joint_state::<6>()) {
        derivative_checks(&StanfordArmTool, q, qd)?;
    }

    #[test]
    fn random_chain_derivatives((q, qd) in joint_state::<8>()) {
        derivative_checks(&RandomRobot5, q, qd)?;
    }
}

#[test]
fn jacobian_at_refuses_links_beyond_the_robot() {
    let q = [0.1; 6];
    assert!(KukaKr1000Titan.jacobian_at(&q, 6, &[0.0; 3]).is_none());
    assert!(KukaKr1000Titan
        .jacobian_at(&q, usize::MAX, &[0.0; 3])
        .is_none());
    // A point of link 0 is moved by joint 1 alone.
    let j = KukaKr1000Titan
        .jacobian_at(&q, 0, &[1.0, 0.0, 0.0])
        .unwrap();
    assert!(j.iter().all(|row| row[1..].iter().all(|&v| v == 0.0)));
    assert!(j.iter().any(|row| row[0] != 0.0));
}

/// The KUKA's flange at q = 0 is where its D-H table puts {6}, and the tool moves it.
#[test]
fn flange_pose_is_frame_n_with_the_tool() {
    let q = [0.0; 6];
    let frames = KukaKr1000Titan::forward_kinematics(&q);
    assert_eq!(KukaKr1000Titan::flange_pose(&q), frames[5]);
    let q7 = [0.2, -0.4, 0.3, -1.2, 0.5, 1.1, -0.7];
    let tool = FrankaPanda::forward_kinematics(&q7)[6].inverse() * FrankaPandaTcp::flange_pose(&q7);
    let expected = [0.0, 0.0, 0.2104];
    assert!(tool
        .origin_array()
        .iter()
        .zip(expected)
        .all(|(a, b)| (a - b).abs() < 1e-12));
    let (s, c) = (-std::f64::consts::FRAC_PI_4).sin_cos();
    let rows = tool.rotation_rows();
    assert!((rows[0][0] - c).abs() < 1e-12 && (rows[1][0] - s).abs() < 1e-12);
}

/// `dh convert` writes the tip's pose as `tool`: the file it writes has the URDF's flange.
#[test]
fn a_converted_urdf_keeps_its_tool() {
    for stem in ["kinova", "skew_chain"] {
        let robot = urdf_robot(stem);
        let text = dh_model::robot_file::to_yaml(&robot, &robot.name, "converted");
        assert!(text.contains("\ntool:\n"), "{stem}");
        let back = Robot::parse("converted.yaml", &text).unwrap_or_else(|e| panic!("{e}"));
        let (urdf, file) = (
            RuntimeRobot::<6>::new(robot).unwrap(),
            RuntimeRobot::<6>::new(back).unwrap(),
        );
        for q in [[0.0; 6], [0.3, -1.1, 0.7, 2.0, -0.4, 1.3]] {
            let (a, b) = (urdf.flange_pose(&q), file.flange_pose(&q));
            assert!(
                (a.rotation - b.rotation).amax() < 1e-14 && (a.origin - b.origin).amax() < 1e-14,
                "{stem}"
            );
        }
    }
}
