//! URDF robots converted to modified D-H, against Pinocchio and MuJoCo reading the same files
//! with their own parsers (`validation/make_urdf_fixtures.py`): 16 serial arms and chains of
//! `example-robot-data` nobody here wrote, the Panda with its fingers locked.

mod support;

use dh_dynamics::model::urdf::{parse_urdf, JointPosition, UrdfOptions};
use dh_dynamics::model::{reference, Chain};
use dh_dynamics::RobotDynamics;
use support::Fixture;

/// At most this far from each engine, relative to the quantity's largest magnitude over the
/// fixture (the goal for URDF input: 1e-9).
const TOLERANCE: f64 = 1e-9;

struct Entry {
    stem: String,
    urdf: String,
    tip: String,
    locked: Vec<String>,
    dof: usize,
    engines: Vec<String>,
    total_mass: f64,
}

fn index() -> Vec<Entry> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/validation/fixtures/urdf/index.json"
    );
    let text = std::fs::read_to_string(path).unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    let strings = |v: &serde_json::Value| -> Vec<String> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|s| s.as_str().unwrap().to_owned())
            .collect()
    };
    json.as_object()
        .unwrap()
        .iter()
        .map(|(stem, e)| Entry {
            stem: stem.clone(),
            urdf: e["urdf"].as_str().unwrap().to_owned(),
            tip: e["tip"].as_str().unwrap().to_owned(),
            locked: strings(&e["locked"]),
            dof: e["dof"].as_u64().unwrap() as usize,
            engines: strings(&e["engines"]),
            total_mass: e["total_mass"].as_f64().unwrap(),
        })
        .collect()
}

fn convert(entry: &Entry) -> dh_dynamics::model::urdf::Conversion {
    let path = format!("{}/{}", env!("CARGO_MANIFEST_DIR"), entry.urdf);
    let text = std::fs::read_to_string(&path).unwrap();
    let options = UrdfOptions {
        tip: Some(entry.tip.clone()),
        locked: entry
            .locked
            .iter()
            .map(|j| (j.clone(), JointPosition::ZERO))
            .collect(),
        ..UrdfOptions::default()
    };
    match parse_urdf(&entry.urdf, &text, &options) {
        Ok(conversion) => conversion,
        // `2dof_planar` makes no type name: a robot file referring to the URDF names it.
        Err(e) if e.to_string().contains("makes no Rust identifier") => {
            let named = UrdfOptions {
                name: Some(entry.stem.clone()),
                ..options
            };
            parse_urdf(&entry.urdf, &text, &named).unwrap_or_else(|e| panic!("{e}"))
        }
        Err(e) => panic!("{e}"),
    }
}

/// Our [moving wrench, gravity wrench, torques] for a state.
type Evaluate<'a> = dyn Fn(&[f64], &[f64], &[f64]) -> Vec<f64> + 'a;

/// The largest difference from either engine over the fixture, relative to each quantity's
/// largest magnitude over the states (the force, the moment, moving and at rest, and each
/// joint's torque); panics beyond `tolerance`.
fn compare(stem: &str, dof: usize, engines: &[String], tolerance: f64, ours: &Evaluate) -> f64 {
    let fixture = Fixture::load(&format!("urdf/{stem}"));
    let n = dof;
    let names = |prefix: &str, count: usize| -> Vec<String> {
        (1..=count).map(|i| format!("{prefix}{i}")).collect()
    };
    let wrench = ["fx", "fy", "fz", "tx", "ty", "tz"];
    let gravity = ["gfx", "gfy", "gfz", "gtx", "gty", "gtz"];
    let computed: Vec<Vec<f64>> = fixture
        .rows
        .iter()
        .map(|row| {
            ours(
                &fixture.columns(row, names("q", n)),
                &fixture.columns(row, names("qd", n)),
                &fixture.columns(row, names("qdd", n)),
            )
        })
        .collect();
    let groups: Vec<std::ops::Range<usize>> = [0..3, 3..6, 6..9, 9..12]
        .into_iter()
        .chain((12..12 + n).map(|k| k..k + 1))
        .collect();
    let mut worst = 0.0f64;
    for engine in engines {
        let mut columns: Vec<String> = wrench.iter().map(|w| format!("{engine}_{w}")).collect();
        columns.extend(gravity.iter().map(|w| format!("{engine}_{w}")));
        columns.extend(names(&format!("{engine}_tau"), n));
        let theirs: Vec<Vec<f64>> = fixture
            .rows
            .iter()
            .map(|row| fixture.columns(row, columns.clone()))
            .collect();
        for group in &groups {
            let scale = theirs
                .iter()
                .flat_map(|r| r[group.clone()].iter())
                .fold(1e-12f64, |m, v| m.max(v.abs()));
            for (a, b) in computed.iter().zip(&theirs) {
                for k in group.clone() {
                    let error = (a[k] - b[k]).abs() / scale;
                    worst = worst.max(error);
                    assert!(
                        error <= tolerance,
                        "{stem} {engine} column {k}: {} vs {} ({error:e} of scale)",
                        a[k],
                        b[k]
                    );
                }
            }
        }
    }
    worst
}

/// The runtime recursion on a converted robot, as [`compare`] wants it.
fn runtime(robot: &dh_dynamics::Robot) -> impl Fn(&[f64], &[f64], &[f64]) -> Vec<f64> {
    let chain = Chain::new(robot);
    move |q, qd, qdd| {
        let n = q.len();
        let moving = reference(&chain, q, qd, qdd);
        let resting = reference(&chain, q, &vec![0.0; n], &vec![0.0; n]);
        let mut out: Vec<f64> = moving
            .force
            .iter()
            .chain(moving.moment.iter())
            .copied()
            .collect();
        out.extend(resting.force.iter().chain(resting.moment.iter()));
        out.extend(&moving.joint_torques);
        out
    }
}

/// A generated type, as [`compare`] wants it.
fn generated<const N: usize>(
    robot: impl RobotDynamics<N>,
) -> impl Fn(&[f64], &[f64], &[f64]) -> Vec<f64> {
    move |q, qd, qdd| {
        let array = |v: &[f64]| -> [f64; N] { v.try_into().unwrap() };
        let (q, qd, qdd) = (array(q), array(qd), array(qdd));
        let (moving, torques) = robot.base_wrench_and_joint_torques(&q, &qd, &qdd);
        let resting = robot.gravity_wrench(&q);
        let mut out: Vec<f64> = moving
            .force
            .iter()
            .chain(moving.moment.iter())
            .copied()
            .collect();
        out.extend(resting.force.iter().chain(resting.moment.iter()));
        out.extend(torques);
        out
    }
}

#[test]
fn every_urdf_matches_both_engines() {
    let entries = index();
    assert_eq!(entries.len(), 18);
    let mut report = Vec::new();
    for entry in &entries {
        let conversion = convert(entry);
        let robot = &conversion.robot;
        assert_eq!(robot.dof(), entry.dof, "{}", entry.stem);
        assert!(
            (robot.total_mass() - entry.total_mass).abs() <= 1e-12 * entry.total_mass,
            "{}: mass {} vs {}",
            entry.stem,
            robot.total_mass(),
            entry.total_mass
        );
        let worst = compare(
            &entry.stem,
            entry.dof,
            &entry.engines,
            TOLERANCE,
            &runtime(robot),
        );
        report.push(format!("{}: {worst:.1e}", entry.stem));
    }
    println!(
        "largest difference of scale per URDF: {}",
        report.join(", ")
    );
}

dh_dynamics::dh_robot!("validation/urdf/ur_description/ur5_robot.urdf");
dh_dynamics::dh_robot!("validation/urdf/synthetic/skew_chain.urdf");
dh_dynamics::dh_robot!("validation/urdf/synthetic/gantry_wrist.urdf");
// The Panda's URDF has two finger joints (a branch): a robot file locks them.
dh_dynamics::dh_robot!("tests/urdf_robots/panda_from_urdf.yaml");

#[test]
fn generated_code_from_urdfs_matches_both_engines() {
    let both = ["pin".to_owned(), "mj".to_owned()];
    let report = [
        compare("ur5_robot", 6, &both, TOLERANCE, &generated(Ur5)),
        compare("skew_chain", 6, &both, TOLERANCE, &generated(SkewChain)),
        compare("gantry_wrist", 5, &both, TOLERANCE, &generated(GantryWrist)),
        compare("panda", 7, &both, TOLERANCE, &generated(PandaFromUrdf)),
    ];
    println!(
        "generated from URDFs (UR5, skew chain, gantry, Panda), largest difference of scale: {}",
        report
            .iter()
            .map(|w| format!("{w:.1e}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
}

// `dh convert validation/urdf/ur_description/ur5_robot.urdf --tip tool0 --name ur5_converted`
// (cli/tests/cli.rs keeps it up to date).
dh_dynamics::dh_robot!("tests/urdf_robots/ur5_converted.yaml");

/// The robot file `dh convert` writes compiles to the numbers of the
/// URDF itself, within 1e-12 of each quantity's scale.
#[test]
fn converted_robot_file_compiles_to_the_urdfs_numbers() {
    let (direct, converted) = (generated(Ur5), generated(Ur5Converted));
    let fixture = Fixture::load("urdf/ur5_robot");
    let names = |prefix: &str| -> Vec<String> { (1..=6).map(|i| format!("{prefix}{i}")).collect() };
    let (mut ours, mut theirs) = (Vec::new(), Vec::new());
    for row in &fixture.rows {
        let state = [names("q"), names("qd"), names("qdd")].map(|n| fixture.columns(row, n));
        ours.push(converted(&state[0], &state[1], &state[2]));
        theirs.push(direct(&state[0], &state[1], &state[2]));
    }
    let groups = [0..3, 3..6, 6..9, 9..12, 12..18];
    for group in groups {
        let scale = theirs
            .iter()
            .flat_map(|r| r[group.clone()].iter())
            .fold(1e-12f64, |m, v| m.max(v.abs()));
        for (a, b) in ours.iter().zip(&theirs) {
            for k in group.clone() {
                assert!(
                    (a[k] - b[k]).abs() <= 1e-12 * scale,
                    "column {k}: {} vs {}",
                    a[k],
                    b[k]
                );
            }
        }
    }
}

/// The hand-written D-H file of the UR5 is the URDF's robot (so the op-count comparison
/// below compares the same robot).
#[test]
fn hand_written_ur5_is_the_urdf_robot() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/urdf_robots/ur5_modified_dh.yaml"
    );
    let robot = dh_dynamics::Robot::from_path(path).unwrap();
    let both = ["pin".to_owned(), "mj".to_owned()];
    compare("ur5_robot", 6, &both, TOLERANCE, &runtime(&robot));
}

/// Code generated from a URDF costs what a hand-written D-H file of the
/// same robot costs, within 5 %, function by function (multiplications and additions).
#[test]
fn urdf_code_costs_what_hand_written_files_cost() {
    let root = env!("CARGO_MANIFEST_DIR");
    // The Panda file ends at joint 7's frame, without the hand: so does the URDF's chain
    // with the tip at `panda_link7` (the hand still merged into the last body). With the tip
    // at `panda_hand`, {N} is the hand's frame, 107 mm out and turned -45 degrees.
    let pairs = [
        (
            "ur5_robot",
            "tool0",
            "tests/urdf_robots/ur5_modified_dh.yaml",
        ),
        ("panda", "panda_link7", "robots/franka_panda.yaml"),
    ];
    for (stem, tip, hand) in pairs {
        let mut entry = index().into_iter().find(|e| e.stem == stem).unwrap();
        entry.tip = tip.to_owned();
        let from_urdf = dh_codegen::op_counts(&convert(&entry).robot);
        let hand_written = dh_codegen::op_counts(
            &dh_dynamics::Robot::from_path(format!("{root}/{hand}")).unwrap(),
        );
        for ((function, ours), (_, theirs)) in from_urdf.iter().zip(&hand_written) {
            for (what, a, b) in [
                (
                    "multiplications",
                    ours.multiplications,
                    theirs.multiplications,
                ),
                ("additions", ours.additions, theirs.additions),
            ] {
                assert!(
                    a as f64 <= 1.05 * b as f64,
                    "{stem} {}: {a} {what} from the URDF, {b} from {hand}",
                    function.name()
                );
            }
            assert_eq!(ours.sin_cos, theirs.sin_cos, "{stem} {}", function.name());
        }
    }
}

/// Capsules from the URDF's collision cylinders, and from a robot file that refers to a URDF,
/// land where the URDF's frames put them (derived by hand from the files' origins).
#[test]
fn capsules_come_from_collision_cylinders_and_robot_files() {
    use dh_dynamics::nalgebra::{Matrix3, Vector3};
    let close = |a: &Vector3<f64>, b: &Vector3<f64>| (a - b).amax() < 1e-12;
    // skew_chain.urdf: the column's cylinder (radius 0.06, length 0.3, centred 0.15 up its z)
    // spans z = 0 .. 0.3 of the column frame, whose origin is the joint `turn`'s: xyz
    // (0.1, -0.05, 0.2), rpy (0.3, -0.2, 0.5) in the root frame. At q = 0 that is where it is;
    // it lies on the joint's own axis, so turning joint 1 does not move it.
    let (r, p, y) = (0.3f64, -0.2f64, 0.5f64);
    let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, r.cos(), -r.sin(), 0.0, r.sin(), r.cos());
    let ry = Matrix3::new(p.cos(), 0.0, p.sin(), 0.0, 1.0, 0.0, -p.sin(), 0.0, p.cos());
    let rz = Matrix3::new(y.cos(), -y.sin(), 0.0, y.sin(), y.cos(), 0.0, 0.0, 0.0, 1.0);
    let origin = Vector3::new(0.1, -0.05, 0.2);
    let top = origin + rz * ry * rx * Vector3::new(0.0, 0.0, 0.3);
    for q1 in [0.0, 0.7] {
        let capsules = SkewChain::capsules(&[q1, 0.0, 0.0, 0.0, 0.0, 0.0]);
        let column = capsules[0].expect("the column has one cylinder");
        assert!(
            close(&column.from, &origin) && close(&column.to, &top),
            "{column:?}"
        );
        assert_eq!(column.radius, 0.06);
    }
    let capsules = SkewChain::capsules(&[0.0; 6]);
    assert!(capsules[1].is_none(), "the arm has no collision geometry");
    assert_eq!(
        capsules[5].map(|c| c.radius),
        Some(0.03),
        "the hand's cylinder"
    );
    // panda_from_urdf.yaml: link 3's frame at q = 0 is the root's turned back to identity,
    // 0.333 + 0.316 m up; its capsule runs from 0.1 below to 0.05 above that.
    let link3 = PandaFromUrdf::capsules(&[0.0; 7])[2].expect("the robot file's capsule");
    assert!(
        close(&link3.from, &Vector3::new(0.0, 0.0, 0.549)),
        "{link3:?}"
    );
    assert!(
        close(&link3.to, &Vector3::new(0.0, 0.0, 0.699)),
        "{link3:?}"
    );
    assert_eq!(link3.radius, 0.06);
}
