//! The payload functions `dh_robot!` generates (`*_with_payload`, `payload_regressor`) against
//! Pinocchio and MuJoCo carrying the same payload fixed to the last link: the reference data of
//! `validation/make_fixtures.py --payload`, a random payload in every row (a few rows empty, a
//! few point masses, the rest rotated boxes with products of inertia).

use dh_dynamics::{Payload, RobotDynamics, Wrench};
use nalgebra::SVector;
use std::collections::BTreeMap;
mod support;
use support::Fixture;

dh_dynamics::dh_robot!("robots/kuka_kr1000.yaml");
dh_dynamics::dh_robot!("robots/franka_panda.yaml");
dh_dynamics::dh_robot!("robots/stanford_arm.yaml");

// Seeded random robots (validation/make_random_robots.py): standard D-H with a last link frame
// {N} away from the last joint's frame (the three files above do not have one), a prismatic
// last joint, millimetres and degrees.
dh_dynamics::dh_robot!("tests/robots/random_robot_1.yaml");
dh_dynamics::dh_robot!("tests/robots/random_robot_2.yaml");
dh_dynamics::dh_robot!("tests/robots/random_robot_3.yaml");
dh_dynamics::dh_robot!("tests/robots/random_robot_4.yaml");
dh_dynamics::dh_robot!("tests/robots/random_robot_5.yaml");
dh_dynamics::dh_robot!("tests/robots/random_robot_6.yaml");

/// The payload's columns: mass (kg), centre of mass in {N} (m), inertia about the centre of
/// mass with the axes of {N} (kg*m^2), in the order of `Payload::new`.
const PAYLOAD_COLUMNS: [&str; 10] = [
    "pl_m", "pl_cx", "pl_cy", "pl_cz", "pl_ixx", "pl_iyy", "pl_izz", "pl_ixy", "pl_ixz", "pl_iyz",
];

/// What the generated functions give for one row.
struct Computed<const N: usize> {
    wrench: Wrench,
    gravity: Wrench,
    torques: [f64; N],
    one_pass: (Wrench, [f64; N]),
    /// `base_wrench` plus `payload_regressor` times the payload's ten parameters.
    by_regressor: Wrench,
}

/// The inherent functions of a generated robot type, as a closure.
macro_rules! generated {
    ($robot:ident) => {
        |q, qd, qdd, payload: &Payload| Computed {
            wrench: $robot::base_wrench_with_payload(q, qd, qdd, payload),
            gravity: $robot::gravity_wrench_with_payload(q, payload),
            torques: $robot::joint_torques_with_payload(q, qd, qdd, payload),
            one_pass: $robot::base_wrench_and_joint_torques_with_payload(q, qd, qdd, payload),
            by_regressor: $robot::base_wrench(q, qd, qdd)
                + Wrench::from(
                    $robot::payload_regressor(q, qd, qdd)
                        * SVector::<f64, 10>::from_column_slice(&payload.parameters()),
                ),
        }
    };
}

/// Every quantity against both engines, at most 1e-9 of that quantity's scale (its largest
/// magnitude over the file, per engine). Returns the largest difference and where it was.
fn check_against_engines<R: RobotDynamics<N> + Default, const N: usize>(
    stem: &str,
    generated: impl Fn(&[f64; N], &[f64; N], &[f64; N], &Payload) -> Computed<N>,
) -> (f64, String) {
    let fixture = Fixture::load(&format!("payload/{stem}"));
    assert!(
        fixture.rows.len() >= 200,
        "{stem}: {} states",
        fixture.rows.len()
    );
    let names = |prefix: &str| {
        (1..=N)
            .map(move |i| format!("{prefix}{i}"))
            .collect::<Vec<_>>()
    };
    // (quantity, engine) -> (ours, theirs, row) over the file.
    let mut groups = BTreeMap::new();
    let mut empty = 0;
    for (k, row) in fixture.rows.iter().enumerate() {
        let q: [f64; N] = fixture.columns(row, names("q")).try_into().unwrap();
        let qd: [f64; N] = fixture.columns(row, names("qd")).try_into().unwrap();
        let qdd: [f64; N] = fixture.columns(row, names("qdd")).try_into().unwrap();
        let v = fixture.columns(row, PAYLOAD_COLUMNS.map(str::to_owned));
        let payload = Payload::new(
            v[0],
            [v[1], v[2], v[3]],
            [v[4], v[5], v[6], v[7], v[8], v[9]],
        )
        .unwrap_or_else(|e| {
            panic!(
                "{stem} row {}: the fixture's payload is refused: {e}",
                k + 1
            )
        });
        if v.iter().all(|&x| x == 0.0) {
            assert_eq!(payload, Payload::NONE);
            empty += 1;
        }
        let ours = generated(&q, &qd, &qdd, &payload);

        // The trait gives what the inherent functions give.
        let r = R::default();
        assert_eq!(
            r.base_wrench_with_payload(&q, &qd, &qdd, &payload),
            ours.wrench
        );
        assert_eq!(r.gravity_wrench_with_payload(&q, &payload), ours.gravity);
        assert_eq!(
            r.joint_torques_with_payload(&q, &qd, &qdd, &payload),
            ours.torques
        );
        assert_eq!(
            r.base_wrench_and_joint_torques_with_payload(&q, &qd, &qdd, &payload),
            ours.one_pass
        );
        let parameters = SVector::<f64, 10>::from_column_slice(&payload.parameters());
        assert_eq!(
            r.base_wrench(&q, &qd, &qdd)
                + Wrench::from(r.payload_regressor(&q, &qd, &qdd) * parameters),
            ours.by_regressor
        );

        for engine in ["pin", "mj"] {
            let col =
                |keys: &[&str]| fixture.columns(row, keys.iter().map(|k| format!("{engine}_{k}")));
            let force = col(&["fx", "fy", "fz"]);
            let moment = col(&["tx", "ty", "tz"]);
            let gravity_force = col(&["gfx", "gfy", "gfz"]);
            let gravity_moment = col(&["gtx", "gty", "gtz"]);
            let torques = fixture.columns(row, names(&format!("{engine}_tau")));
            let pairs = [
                ("force", ours.wrench.force.as_slice(), &force),
                ("moment", ours.wrench.moment.as_slice(), &moment),
                (
                    "gravity force",
                    ours.gravity.force.as_slice(),
                    &gravity_force,
                ),
                (
                    "gravity moment",
                    ours.gravity.moment.as_slice(),
                    &gravity_moment,
                ),
                ("joint torques", &ours.torques[..], &torques),
                ("one-pass force", ours.one_pass.0.force.as_slice(), &force),
                (
                    "one-pass moment",
                    ours.one_pass.0.moment.as_slice(),
                    &moment,
                ),
                ("one-pass joint torques", &ours.one_pass.1[..], &torques),
                (
                    "base_wrench + regressor * parameters, force",
                    ours.by_regressor.force.as_slice(),
                    &force,
                ),
                (
                    "base_wrench + regressor * parameters, moment",
                    ours.by_regressor.moment.as_slice(),
                    &moment,
                ),
            ];
            for (what, a, b) in pairs {
                assert_eq!(a.len(), b.len());
                let group: &mut Vec<(f64, f64, usize)> = groups.entry((what, engine)).or_default();
                group.extend(a.iter().zip(b).map(|(a, b)| (*a, *b, k)));
            }
        }
    }
    assert!(empty > 0, "{stem}: no row without a payload");
    let mut worst = (0.0f64, String::new());
    for ((what, engine), values) in &groups {
        let scale = values.iter().fold(1e-9f64, |m, v| m.max(v.1.abs()));
        for &(a, b, k) in values {
            let error = (a - b).abs() / scale;
            assert!(
                error <= 1e-9,
                "{stem} {engine} {what}, row {}: {a} vs {b} ({error:e} of scale {scale:e})",
                k + 1
            );
            if error > worst.0 {
                worst = (error, format!("{engine} {what}"));
            }
        }
    }
    worst
}

#[test]
fn payload_agrees_with_pinocchio_and_mujoco() {
    let worst = [
        (
            "kuka_kr1000",
            check_against_engines::<KukaKr1000Titan, 6>("kuka_kr1000", generated!(KukaKr1000Titan)),
        ),
        (
            "franka_panda",
            check_against_engines::<FrankaPanda, 7>("franka_panda", generated!(FrankaPanda)),
        ),
        (
            "stanford_arm",
            check_against_engines::<StanfordArm, 6>("stanford_arm", generated!(StanfordArm)),
        ),
    ];
    for (robot, (error, what)) in &worst {
        println!("{robot} with payload: largest difference {error:.2e} of scale ({what})");
    }
    let files = std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/robots"))
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .file_name()
                .to_string_lossy()
                .ends_with(".yaml")
        })
        .count();
    assert_eq!(
        files,
        worst.len(),
        "every robot file is checked with a payload"
    );
}

#[test]
fn random_robots_with_payload_agree_with_pinocchio_and_mujoco() {
    let worst = [
        check_against_engines::<RandomRobot1, 1>("random/random_robot_1", generated!(RandomRobot1)),
        check_against_engines::<RandomRobot2, 2>("random/random_robot_2", generated!(RandomRobot2)),
        check_against_engines::<RandomRobot3, 3>("random/random_robot_3", generated!(RandomRobot3)),
        check_against_engines::<RandomRobot4, 5>("random/random_robot_4", generated!(RandomRobot4)),
        check_against_engines::<RandomRobot5, 8>("random/random_robot_5", generated!(RandomRobot5)),
        check_against_engines::<RandomRobot6, 12>(
            "random/random_robot_6",
            generated!(RandomRobot6),
        ),
    ];
    let (error, what) = worst.iter().max_by(|a, b| a.0.total_cmp(&b.0)).unwrap();
    println!("random robots with payload: largest difference {error:.2e} of scale ({what})");
    let files = std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/robots"))
        .unwrap()
        .count();
    assert_eq!(
        files,
        worst.len(),
        "every file in tests/robots is checked with a payload"
    );
}

#[test]
fn kuka_at_rest_reads_its_weight_and_the_payloads() {
    // 1000 kg off the flange: at rest the sensor reads force [0, 0, -g (total mass + 1000)].
    let payload = Payload::new(
        1000.0,
        [0.1, -0.2, 0.3],
        [120.0, 100.0, 90.0, 5.0, -3.0, 2.0],
    )
    .unwrap();
    let q = [0.3, -0.2, 0.5, 0.1, 0.4, -0.6];
    let w = KukaKr1000Titan::gravity_wrench_with_payload(&q, &payload);
    assert!(w.force[0].abs() < 1e-9 && w.force[1].abs() < 1e-9);
    let weight = 9.80665 * (KukaKr1000Titan::TOTAL_MASS + 1000.0);
    assert!(
        (w.force[2] + weight).abs() < 1e-9 * weight,
        "{}",
        w.force[2]
    );
    // Nothing carried changes nothing.
    let (qd, qdd) = (
        [0.2, -0.1, 0.3, 0.5, -0.4, 0.1],
        [1.0, -2.0, 0.5, 3.0, -1.0, 2.0],
    );
    let none = Payload::NONE;
    let plain = KukaKr1000Titan::base_wrench(&q, &qd, &qdd);
    let with = KukaKr1000Titan::base_wrench_with_payload(&q, &qd, &qdd, &none);
    let scale = plain.to_array().iter().fold(1e-9f64, |m, v| m.max(v.abs()));
    for (a, b) in with.to_array().iter().zip(plain.to_array()) {
        assert!((a - b).abs() <= 1e-12 * scale, "{a} vs {b}");
    }
}

/// A state that exercises every term: velocities and accelerations on every joint.
fn state<const N: usize>(k: usize) -> ([f64; N], [f64; N], [f64; N]) {
    let x = |i: usize, scale: f64| scale * ((7 * i + 3 * k) as f64 * 0.37).sin();
    (
        std::array::from_fn(|i| x(i, 2.5)),
        std::array::from_fn(|i| x(i + 11, 1.5)),
        std::array::from_fn(|i| x(i + 23, 4.0)),
    )
}

/// With `Payload::NONE` every payload function gives what the plain one gives, to 1e-12 of
/// scale.
#[test]
fn no_payload_is_the_plain_robot() {
    fn check<R: RobotDynamics<N> + Default, const N: usize>() {
        let r = R::default();
        for k in 0..50 {
            let (q, qd, qdd) = state::<N>(k);
            let none = Payload::NONE;
            let pairs = [
                (
                    r.base_wrench(&q, &qd, &qdd),
                    r.base_wrench_with_payload(&q, &qd, &qdd, &none),
                ),
                (
                    r.gravity_wrench(&q),
                    r.gravity_wrench_with_payload(&q, &none),
                ),
            ];
            for (plain, with) in pairs {
                let scale = plain.force.norm().max(plain.moment.norm());
                assert!((plain - with).force.norm() <= 1e-12 * scale, "{}", r.name());
                assert!(
                    (plain - with).moment.norm() <= 1e-12 * scale,
                    "{}",
                    r.name()
                );
            }
            let (plain, with) = (
                r.joint_torques(&q, &qd, &qdd),
                r.joint_torques_with_payload(&q, &qd, &qdd, &none),
            );
            let scale = plain.iter().fold(1e-9f64, |m, v| m.max(v.abs()));
            for (a, b) in plain.iter().zip(&with) {
                assert!((a - b).abs() <= 1e-12 * scale, "{}", r.name());
            }
        }
    }
    check::<KukaKr1000Titan, 6>();
    check::<FrankaPanda, 7>();
    check::<StanfordArm, 6>();
    check::<RandomRobot1, { RandomRobot1::DOF }>();
    check::<RandomRobot5, { RandomRobot5::DOF }>();
}

/// A payload is a rigid body fixed to the last link: merging it into that link of the robot
/// file by hand (combined mass, centre of mass and inertia by the parallel-axis theorem) and
/// evaluating the merged file at run time gives what the payload functions give.
#[test]
fn a_payload_is_part_of_the_last_link() {
    fn check<R: RobotDynamics<N> + Default, const N: usize>(file: &str) {
        use nalgebra::{Matrix3, Vector3};
        let payload =
            Payload::new(40.0, [0.12, -0.05, 0.3], [2.0, 2.5, 1.5, 0.1, -0.2, 0.05]).unwrap();
        let mut robot = dh_dynamics::Robot::from_path(file).unwrap();
        let link = &mut robot.joints[N - 1].link;
        let (m1, c1, i1) = (link.mass, link.com, link.inertia.matrix());
        let (m2, c2, i2) = (payload.mass(), payload.com(), payload.inertia_about_com());
        let m = m1 + m2;
        let c = (c1 * m1 + c2 * m2) / m;
        let shift = |d: Vector3<f64>, mass: f64| {
            (Matrix3::identity() * d.dot(&d) - d * d.transpose()) * mass
        };
        let i = i1 + shift(c1 - c, m1) + i2 + shift(c2 - c, m2);
        link.mass = m;
        link.com = c;
        link.inertia.xx = i[(0, 0)];
        link.inertia.yy = i[(1, 1)];
        link.inertia.zz = i[(2, 2)];
        link.inertia.xy = i[(0, 1)];
        link.inertia.xz = i[(0, 2)];
        link.inertia.yz = i[(1, 2)];
        let merged = dh_dynamics::RuntimeRobot::<N>::new(robot).unwrap();
        let r = R::default();
        for k in 0..50 {
            let (q, qd, qdd) = state::<N>(k);
            let (w, tau) = r.base_wrench_and_joint_torques_with_payload(&q, &qd, &qdd, &payload);
            let (w_ref, tau_ref) = merged.base_wrench_and_joint_torques(&q, &qd, &qdd);
            let scale = w_ref.force.norm().max(w_ref.moment.norm());
            assert!(
                (w - w_ref).force.norm() <= 1e-12 * scale,
                "{file}: {w:?} vs {w_ref:?}"
            );
            assert!(
                (w - w_ref).moment.norm() <= 1e-12 * scale,
                "{file}: {w:?} vs {w_ref:?}"
            );
            let scale = tau_ref.iter().fold(1e-9f64, |m, v| m.max(v.abs()));
            for (a, b) in tau.iter().zip(&tau_ref) {
                assert!(
                    (a - b).abs() <= 1e-12 * scale,
                    "{file}: {tau:?} vs {tau_ref:?}"
                );
            }
        }
    }
    check::<KukaKr1000Titan, 6>("robots/kuka_kr1000.yaml");
    check::<StanfordArm, 6>("robots/stanford_arm.yaml");
    // Standard D-H: {N} is not the chain's last joint frame.
    check::<RandomRobot1, { RandomRobot1::DOF }>("tests/robots/random_robot_1.yaml");
    check::<RandomRobot5, { RandomRobot5::DOF }>("tests/robots/random_robot_5.yaml");
}
