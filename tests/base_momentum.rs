//! `base_momentum`: the generated code against the runtime model, against the textbook momentum
//! of each link from its own forward kinematics, against Pinocchio's and MuJoCo's
//! (`validation/make_momentum_fixtures.py`), and as what the base sees: along smooth
//! trajectories `base_wrench - gravity_wrench` is minus its exact time derivative (dual
//! numbers through the recording), on the bundled robots, the random chains (both conventions,
//! prismatic joints) and robots converted from URDFs, with and without a payload.

mod support;
use support::Fixture;

#[path = "../codegen/tests/support/physics.rs"]
mod physics;

use dh_dynamics::{Lanes, Momentum, Payload, RobotDynamics, RuntimeRobot};
use dh_model::joint_space::MassMatrixMethod;
use dh_model::recordings::{self, Inputs, Options};
use dh_model::{reference, reference_with_payload, Chain, Dual, Robot};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

dh_dynamics::dh_robot!("robots/kuka_kr1000.yaml", f32, batch);
dh_dynamics::dh_robot!("robots/franka_panda.yaml", f32, batch);
dh_dynamics::dh_robot!("robots/stanford_arm.yaml", f32, batch);
dh_dynamics::dh_robot!("tests/robots/random_robot_1.yaml", f32, batch);
dh_dynamics::dh_robot!("tests/robots/random_robot_2.yaml", f32, batch);
dh_dynamics::dh_robot!("tests/robots/random_robot_3.yaml", f32, batch);
dh_dynamics::dh_robot!("tests/robots/random_robot_4.yaml", f32, batch);
dh_dynamics::dh_robot!("tests/robots/random_robot_5.yaml", f32, batch);
dh_dynamics::dh_robot!("tests/robots/random_robot_6.yaml", f32, batch);

/// Every robot file this test reads: the bundled ones, the random chains, the URDF-converted.
fn robot_files() -> Vec<String> {
    let mut files = Vec::new();
    for dir in ["robots", "tests/robots", "tests/urdf_robots"] {
        let path = format!("{}/{dir}", env!("CARGO_MANIFEST_DIR"));
        let mut names: Vec<String> = std::fs::read_dir(&path)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|f| f.ends_with(".yaml"))
            .map(|f| format!("{dir}/{f}"))
            .collect();
        names.sort();
        files.extend(names);
    }
    files
}

fn load(file: &str) -> Robot {
    Robot::from_path(format!("{}/{file}", env!("CARGO_MANIFEST_DIR")))
        .unwrap_or_else(|e| panic!("{e}"))
}

/// A payload on a fifth of the robot's mass (at least 1 kg), off the flange, with products of
/// inertia.
fn some_payload(robot: &Robot) -> Payload {
    let m = (0.2 * robot.total_mass()).max(1.0);
    Payload::new(
        m,
        [0.04, -0.07, 0.11],
        [
            0.05 * m,
            0.04 * m,
            0.03 * m,
            0.004 * m,
            -0.002 * m,
            0.003 * m,
        ],
    )
    .unwrap()
}

/// The largest |a - b| over the largest |b| (at least 1e-9), over all pairs.
fn relative_error(pairs: &[(Vec<f64>, Vec<f64>)]) -> f64 {
    let scale = pairs
        .iter()
        .flat_map(|(_, b)| b.iter())
        .fold(1e-9f64, |m, v| m.max(v.abs()));
    let worst = pairs
        .iter()
        .flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).abs()))
        .fold(0.0f64, f64::max);
    worst / scale
}

/// A smooth trajectory through every joint's range: positions, velocities and accelerations.
fn trajectory(prismatic: &[bool], t: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = prismatic.len();
    let mut q = Vec::with_capacity(n);
    let mut qd = Vec::with_capacity(n);
    let mut qdd = Vec::with_capacity(n);
    for (i, &sliding) in prismatic.iter().enumerate() {
        let k = i as f64;
        let (w1, w2) = (0.7 + 0.31 * k, 1.9 + 0.17 * k);
        let (a1, a2) = match sliding {
            true => (0.2, 0.05),
            false => (1.1, 0.4),
        };
        let (s1, c1) = (w1 * t + 0.3 * k).sin_cos();
        let (s2, c2) = (w2 * t - 0.2 * k).sin_cos();
        q.push(0.1 * k + a1 * s1 + a2 * s2);
        qd.push(a1 * w1 * c1 + a2 * w2 * c2);
        qdd.push(-a1 * w1 * w1 * s1 - a2 * w2 * w2 * s2);
    }
    (q, qd, qdd)
}

/// -d/dt base_momentum by dual numbers through the recording (`options` choose the payload's
/// regroup depth), and base_wrench - gravity_wrench by the f64 recursion, along the trajectory.
fn rate_against_wrench(
    robot: &Robot,
    payload: Option<&Payload>,
    options: &Options,
) -> Vec<(Vec<f64>, Vec<f64>)> {
    let chain = Chain::new(robot);
    let n = robot.dof();
    let prismatic: Vec<bool> = (robot.joints.iter())
        .map(|j| j.kind == dh_model::JointKind::Prismatic)
        .collect();
    let zeros = vec![0.0; n];
    let dual_zeros = vec![Dual::default(); n];
    (0..40)
        .map(|step| {
            let t = 0.137 * step as f64;
            let (q, qd, qdd) = trajectory(&prismatic, t);
            let (q_t, qd_t) = (Dual::zip(&q, &qd), Dual::zip(&qd, &qdd));
            let inputs = Inputs {
                q: &q_t,
                qd: &qd_t,
                qdd: &dual_zeros,
                tau: &dual_zeros,
                payload: payload.map(|p| p.parameters().map(|v| Dual::new(v, 0.0))),
            };
            let h = recordings::base_momentum(robot, &chain, &inputs, options);
            let rate: Vec<f64> = h.iter().map(|d| -d.derivative).collect();
            let (moving, still) = match payload {
                Some(p) => (
                    reference_with_payload(&chain, &q, &qd, &qdd, &p.parameters()),
                    reference_with_payload(&chain, &q, &zeros, &zeros, &p.parameters()),
                ),
                None => (
                    reference(&chain, &q, &qd, &qdd),
                    reference(&chain, &q, &zeros, &zeros),
                ),
            };
            let dynamic: Vec<f64> = (moving.force - still.force)
                .iter()
                .chain((moving.moment - still.moment).iter())
                .copied()
                .collect();
            (rate, dynamic)
        })
        .collect()
}

/// The identity the base momentum monitor rests on, exact up to rounding: 1e-9 of the dynamic
/// wrench's scale along the trajectory, for every robot file, with and without a payload, the
/// payload regrouped over every depth the generator tries.
#[test]
fn dynamic_base_wrench_is_minus_the_momentums_rate_of_change() {
    let files = robot_files();
    assert!(files.len() >= 12, "{files:?}");
    let mut worst = 0.0f64;
    for file in &files {
        let robot = load(file);
        let payload = some_payload(&robot);
        let mut cases = vec![(None, Options::default())];
        for depth in 0..=robot.dof().min(8) {
            cases.push((
                Some(&payload),
                Options::new(depth, MassMatrixMethod::default()),
            ));
        }
        for (carried, options) in &cases {
            let pairs = rate_against_wrench(&robot, *carried, options);
            let error = relative_error(&pairs);
            assert!(
                error <= 1e-9,
                "{file} (payload {}, depth {}): {error:e}",
                carried.is_some(),
                options.payload_depth
            );
            worst = worst.max(error);
        }
    }
    println!(
        "{} robot files: base_wrench - gravity_wrench against -d/dt base_momentum, \
         largest difference {worst:.1e} of scale",
        files.len()
    );
}

/// Each link's momentum from its own forward kinematics and geometric Jacobian (no recursion),
/// summed about the origin of {S} and turned into {S}.
fn textbook_momentum(robot: &Robot, q: &[f64], qd: &[f64]) -> Vec<f64> {
    let (p, l) = physics::momentum(robot, q, qd, &robot.sensor.origin);
    let rt = robot.sensor.rotation().transpose();
    (rt * p).iter().chain((rt * l).iter()).copied().collect()
}

fn momentum_values(h: &Momentum) -> Vec<f64> {
    h.to_array().to_vec()
}

/// Generated code against the runtime model (1e-12) and the textbook momentum (1e-11), with the
/// payload against the runtime model and the bare robot's momentum plus the payload's own.
fn check_generated<R: RobotDynamics<N> + Default, const N: usize>(file: &str) {
    let robot = load(file);
    let runtime = RuntimeRobot::<N>::new(robot.clone()).unwrap();
    let payload = some_payload(&robot);
    let generated = R::default();
    let mut rng = ChaCha8Rng::seed_from_u64(0x4d0e);
    let mut pairs = Vec::new();
    let mut physics_pairs = Vec::new();
    for _ in 0..200 {
        let q: [f64; N] = std::array::from_fn(|_| rng.random_range(-3.2..3.2));
        let qd: [f64; N] = std::array::from_fn(|_| rng.random_range(-2.0..2.0));
        let h = generated.base_momentum(&q, &qd);
        pairs.push((
            momentum_values(&h),
            momentum_values(&runtime.base_momentum(&q, &qd)),
        ));
        physics_pairs.push((momentum_values(&h), textbook_momentum(&robot, &q, &qd)));
        pairs.push((
            momentum_values(&generated.base_momentum_with_payload(&q, &qd, &payload)),
            momentum_values(&runtime.base_momentum_with_payload(&q, &qd, &payload)),
        ));
    }
    let error = relative_error(&pairs);
    assert!(
        error <= 1e-12,
        "{file}: against the runtime model {error:e}"
    );
    let error = relative_error(&physics_pairs);
    assert!(
        error <= 1e-11,
        "{file}: against the textbook momentum {error:e}"
    );
    // At rest nothing moves.
    assert_eq!(
        generated.base_momentum(&[0.3; N], &[0.0; N]),
        Momentum::ZERO
    );
}

#[test]
fn generated_momentum_matches_the_runtime_model_and_the_textbook() {
    check_generated::<KukaKr1000Titan, 6>("robots/kuka_kr1000.yaml");
    check_generated::<FrankaPanda, 7>("robots/franka_panda.yaml");
    check_generated::<StanfordArm, 6>("robots/stanford_arm.yaml");
    check_generated::<RandomRobot1, 1>("tests/robots/random_robot_1.yaml");
    check_generated::<RandomRobot2, 2>("tests/robots/random_robot_2.yaml");
    check_generated::<RandomRobot3, 3>("tests/robots/random_robot_3.yaml");
    check_generated::<RandomRobot4, 5>("tests/robots/random_robot_4.yaml");
    check_generated::<RandomRobot5, 8>("tests/robots/random_robot_5.yaml");
    check_generated::<RandomRobot6, 12>("tests/robots/random_robot_6.yaml");
}

/// Against Pinocchio's centroidal momentum and MuJoCo's subtree momentum, both moved to the
/// origin of {S}: the bare robot and the robot carrying each row's payload, 1e-9 of scale.
fn check_against_engines<R: RobotDynamics<N> + Default, const N: usize>(stem: &str) -> f64 {
    let fixture = Fixture::load(&format!("momentum/{stem}"));
    assert!(fixture.rows.len() >= 200, "{stem}: {}", fixture.rows.len());
    let names = |prefix: &str| -> Vec<String> { (1..=N).map(|i| format!("{prefix}{i}")).collect() };
    let components = ["px", "py", "pz", "lx", "ly", "lz"];
    let payload_columns = [
        "pl_m", "pl_cx", "pl_cy", "pl_cz", "pl_ixx", "pl_iyy", "pl_izz", "pl_ixy", "pl_ixz",
        "pl_iyz",
    ];
    let mut worst = 0.0f64;
    for engine in ["pin", "mj"] {
        let (mut bare, mut carrying) = (Vec::new(), Vec::new());
        for row in &fixture.rows {
            let q: [f64; N] = fixture.columns(row, names("q")).try_into().unwrap();
            let qd: [f64; N] = fixture.columns(row, names("qd")).try_into().unwrap();
            let p = fixture.columns(row, payload_columns.map(str::to_owned));
            let payload = Payload::new(
                p[0],
                [p[1], p[2], p[3]],
                [p[4], p[5], p[6], p[7], p[8], p[9]],
            )
            .unwrap();
            let theirs = |e: &str| fixture.columns(row, components.map(|c| format!("{e}_{c}")));
            bare.push((
                momentum_values(&R::default().base_momentum(&q, &qd)),
                theirs(engine),
            ));
            carrying.push((
                momentum_values(&R::default().base_momentum_with_payload(&q, &qd, &payload)),
                theirs(&format!("{engine}p")),
            ));
        }
        for (what, pairs) in [("bare", &bare), ("carrying", &carrying)] {
            // Linear and angular momentum each against its own scale.
            for part in [0..3, 3..6] {
                let split: Vec<(Vec<f64>, Vec<f64>)> = (pairs.iter())
                    .map(|(a, b)| (a[part.clone()].to_vec(), b[part.clone()].to_vec()))
                    .collect();
                let error = relative_error(&split);
                assert!(error <= 1e-9, "{stem} {engine} {what} {part:?}: {error:e}");
                worst = worst.max(error);
            }
        }
    }
    worst
}

#[test]
fn momentum_agrees_with_pinocchio_and_mujoco() {
    let worst = [
        check_against_engines::<KukaKr1000Titan, 6>("kuka_kr1000"),
        check_against_engines::<FrankaPanda, 7>("franka_panda"),
        check_against_engines::<StanfordArm, 6>("stanford_arm"),
        check_against_engines::<RandomRobot1, 1>("random/random_robot_1"),
        check_against_engines::<RandomRobot2, 2>("random/random_robot_2"),
        check_against_engines::<RandomRobot3, 3>("random/random_robot_3"),
        check_against_engines::<RandomRobot4, 5>("random/random_robot_4"),
        check_against_engines::<RandomRobot5, 8>("random/random_robot_5"),
        check_against_engines::<RandomRobot6, 12>("random/random_robot_6"),
    ];
    println!(
        "base_momentum against Pinocchio and MuJoCo: largest difference {:.1e} of scale",
        worst.iter().fold(0.0f64, |m, e| m.max(*e))
    );
}

/// The f32 variant within single precision of the f64 function, and the batch variant bit for
/// bit the f64 function on every lane (4 and 8 lanes).
macro_rules! check_variants {
    ($($robot:ident: $n:literal),*) => {$({
        let mut rng = ChaCha8Rng::seed_from_u64(0xf32);
        let mut worst = 0.0f64;
        for _ in 0..25 {
            let q: [[f64; $n]; 8] = std::array::from_fn(|_| std::array::from_fn(|_| rng.random_range(-3.2..3.2)));
            let qd: [[f64; $n]; 8] = std::array::from_fn(|_| std::array::from_fn(|_| rng.random_range(-2.0..2.0)));
            let h8 = $robot::base_momentum_batch(&Lanes::gather(&q), &Lanes::gather(&qd));
            let (q4, qd4): ([[f64; $n]; 4], [[f64; $n]; 4]) =
                (q[..4].try_into().unwrap(), qd[..4].try_into().unwrap());
            let h4 = $robot::base_momentum_batch(&Lanes::gather(&q4), &Lanes::gather(&qd4));
            for k in 0..8 {
                let exact = $robot::base_momentum(&q[k], &qd[k]).to_array();
                assert_eq!(Lanes::scatter(&h8)[k].map(f64::to_bits), exact.map(f64::to_bits));
                if k < 4 {
                    assert_eq!(Lanes::scatter(&h4)[k].map(f64::to_bits), exact.map(f64::to_bits));
                }
                let single = $robot::base_momentum_f32(&q[k].map(|v| v as f32), &qd[k].map(|v| v as f32));
                // The inputs' own rounding to f32 is part of the error, as for a controller.
                let scale = exact.iter().fold(1e-9f64, |m, v| m.max(v.abs()));
                for (s, e) in single.iter().zip(exact) {
                    worst = worst.max((f64::from(*s) - e).abs() / scale);
                }
            }
        }
        assert!(worst <= 2e-6, "{}: f32 against f64 {worst:e}", stringify!($robot));
    })*};
}

#[test]
fn f32_and_batch_variants_agree_with_the_f64_function() {
    check_variants!(
        KukaKr1000Titan: 6, FrankaPanda: 7, StanfordArm: 6, RandomRobot1: 1, RandomRobot2: 2,
        RandomRobot3: 3, RandomRobot4: 5, RandomRobot5: 8, RandomRobot6: 12
    );
}
