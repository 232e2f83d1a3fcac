//! The f32 and batch variants (`dh_robot!(path, f32, batch)`): batches bit for bit the f64
//! functions on every lane (the path this CPU takes, and the baseline and AVX2 bodies
//! directly), f32 against Pinocchio's values within single precision, on the robots of robots/ and the random robots (every convention, unit and
//! joint type).

mod support;
use support::Fixture;

use dh_dynamics::{Lanes, RobotDynamics};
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

/// The variants of one generated type, so the checks can be written once.
trait Variants<const N: usize>: RobotDynamics<N> + Default {
    fn one_pass_f32(q: &[f32; N], qd: &[f32; N], qdd: &[f32; N]) -> ([f32; 6], [f32; N]);
    fn gravity_f32(q: &[f32; N]) -> [f32; 6];
    fn one_pass_4(
        q: &[Lanes<4>; N],
        qd: &[Lanes<4>; N],
        qdd: &[Lanes<4>; N],
    ) -> ([Lanes<4>; 6], [Lanes<4>; N]);
    fn base_4(q: &[Lanes<4>; N], qd: &[Lanes<4>; N], qdd: &[Lanes<4>; N]) -> [Lanes<4>; 6];
    fn torques_4(q: &[Lanes<4>; N], qd: &[Lanes<4>; N], qdd: &[Lanes<4>; N]) -> [Lanes<4>; N];
    fn gravity_4(q: &[Lanes<4>; N]) -> [Lanes<4>; 6];
    fn one_pass_8(
        q: &[Lanes<8>; N],
        qd: &[Lanes<8>; N],
        qdd: &[Lanes<8>; N],
    ) -> ([Lanes<8>; 6], [Lanes<8>; N]);
    /// The two compiled bodies behind `one_pass_4`, called directly: the build's target and,
    /// where the CPU has it, AVX2.
    #[allow(clippy::type_complexity)]
    fn one_pass_4_paths(
        q: &[Lanes<4>; N],
        qd: &[Lanes<4>; N],
        qdd: &[Lanes<4>; N],
    ) -> Vec<([Lanes<4>; 6], [Lanes<4>; N])>;
}

macro_rules! variants {
    ($($robot:ident: $n:literal),*) => {$(
        impl Variants<$n> for $robot {
            fn one_pass_f32(q: &[f32; $n], qd: &[f32; $n], qdd: &[f32; $n]) -> ([f32; 6], [f32; $n]) {
                $robot::base_wrench_and_joint_torques_f32(q, qd, qdd)
            }
            fn gravity_f32(q: &[f32; $n]) -> [f32; 6] {
                $robot::gravity_wrench_f32(q)
            }
            fn one_pass_4(q: &[Lanes<4>; $n], qd: &[Lanes<4>; $n], qdd: &[Lanes<4>; $n])
                -> ([Lanes<4>; 6], [Lanes<4>; $n]) {
                $robot::base_wrench_and_joint_torques_batch(q, qd, qdd)
            }
            fn base_4(q: &[Lanes<4>; $n], qd: &[Lanes<4>; $n], qdd: &[Lanes<4>; $n]) -> [Lanes<4>; 6] {
                $robot::base_wrench_batch(q, qd, qdd)
            }
            fn torques_4(q: &[Lanes<4>; $n], qd: &[Lanes<4>; $n], qdd: &[Lanes<4>; $n]) -> [Lanes<4>; $n] {
                $robot::joint_torques_batch(q, qd, qdd)
            }
            fn gravity_4(q: &[Lanes<4>; $n]) -> [Lanes<4>; 6] {
                $robot::gravity_wrench_batch(q)
            }
            fn one_pass_8(q: &[Lanes<8>; $n], qd: &[Lanes<8>; $n], qdd: &[Lanes<8>; $n])
                -> ([Lanes<8>; 6], [Lanes<8>; $n]) {
                $robot::base_wrench_and_joint_torques_batch(q, qd, qdd)
            }
            fn one_pass_4_paths(q: &[Lanes<4>; $n], qd: &[Lanes<4>; $n], qdd: &[Lanes<4>; $n])
                -> Vec<([Lanes<4>; 6], [Lanes<4>; $n])> {
                let mut results = vec![$robot::__base_wrench_and_joint_torques_batch(q, qd, qdd)];
                #[cfg(target_arch = "x86_64")]
                if std::is_x86_feature_detected!("avx2") {
                    // SAFETY: the CPU has AVX2, checked just now.
                    results.push(unsafe {
                        $robot::__base_wrench_and_joint_torques_batch_avx2(q, qd, qdd)
                    });
                }
                results
            }
        }
    )*};
}

variants!(
    KukaKr1000Titan: 6, FrankaPanda: 7, StanfordArm: 6, RandomRobot1: 1, RandomRobot2: 2,
    RandomRobot3: 3, RandomRobot4: 5, RandomRobot5: 8, RandomRobot6: 12
);

fn wrench_array(w: &dh_dynamics::Wrench) -> [f64; 6] {
    [
        w.force.x, w.force.y, w.force.z, w.moment.x, w.moment.y, w.moment.z,
    ]
}

fn bits<const M: usize>(values: &[f64; M]) -> [u64; M] {
    values.map(f64::to_bits)
}

/// Lanes of `L` random states (angles beyond one turn included) against the f64 functions.
fn batches_match<R: Variants<N>, const N: usize>() {
    let robot = R::default();
    let mut rng = ChaCha8Rng::seed_from_u64(0xba7c);
    let mut state = |r: f64| -> [[f64; N]; 8] {
        std::array::from_fn(|_| std::array::from_fn(|_| rng.random_range(-r..r)))
    };
    for round in 0..50 {
        let (mut q, qd, qdd) = (state(7.0), state(2.0), state(5.0));
        // Now and then a lane beyond the kernel's range, which falls back to libm.
        if round % 5 == 0 {
            q[round % 4][0] = 2.5e5;
        }
        let (q4, qd4, qdd4) = (
            Lanes::gather(&q[..4].try_into().unwrap()),
            Lanes::gather(&qd[..4].try_into().unwrap()),
            Lanes::gather(&qdd[..4].try_into().unwrap()),
        );
        let (w4, tau4) = R::one_pass_4(&q4, &qd4, &qdd4);
        let (base4, torques4, gravity4) = (
            R::base_4(&q4, &qd4, &qdd4),
            R::torques_4(&q4, &qd4, &qdd4),
            R::gravity_4(&q4),
        );
        let (w8, tau8) = R::one_pass_8(
            &Lanes::gather(&q),
            &Lanes::gather(&qd),
            &Lanes::gather(&qdd),
        );
        let paths = R::one_pass_4_paths(&q4, &qd4, &qdd4);
        #[cfg(target_arch = "x86_64")]
        let avx2 = std::is_x86_feature_detected!("avx2");
        #[cfg(not(target_arch = "x86_64"))]
        let avx2 = false;
        assert_eq!(paths.len(), if avx2 { 2 } else { 1 });
        for k in 0..8 {
            let (wrench, tau) = robot.base_wrench_and_joint_torques(&q[k], &qd[k], &qdd[k]);
            let wrench = wrench_array(&wrench);
            assert_eq!(
                bits(&Lanes::scatter(&w8)[k]),
                bits(&wrench),
                "{} lane {k}",
                robot.name()
            );
            assert_eq!(bits(&Lanes::scatter(&tau8)[k]), bits(&tau));
            if k < 4 {
                for (w, tau_path) in &paths {
                    assert_eq!(bits(&Lanes::scatter(w)[k]), bits(&wrench));
                    assert_eq!(bits(&Lanes::scatter(tau_path)[k]), bits(&tau));
                }
                assert_eq!(bits(&Lanes::scatter(&w4)[k]), bits(&wrench));
                assert_eq!(bits(&Lanes::scatter(&tau4)[k]), bits(&tau));
                assert_eq!(bits(&Lanes::scatter(&base4)[k]), bits(&wrench));
                assert_eq!(
                    bits(&Lanes::scatter(&torques4)[k]),
                    bits(&robot.joint_torques(&q[k], &qd[k], &qdd[k]))
                );
                assert_eq!(
                    bits(&Lanes::scatter(&gravity4)[k]),
                    bits(&wrench_array(&robot.gravity_wrench(&q[k])))
                );
            }
        }
    }
}

#[test]
fn batches_are_bit_for_bit_the_f64_functions() {
    batches_match::<KukaKr1000Titan, 6>();
    batches_match::<FrankaPanda, 7>();
    batches_match::<StanfordArm, 6>();
    batches_match::<RandomRobot1, 1>();
    batches_match::<RandomRobot2, 2>();
    batches_match::<RandomRobot3, 3>();
    batches_match::<RandomRobot4, 5>();
    batches_match::<RandomRobot5, 8>();
    batches_match::<RandomRobot6, 12>();
}

/// The f32 one pass on a fixture's states against Pinocchio's values: the largest error of
/// each quantity relative to that quantity's largest magnitude over the states.
fn f32_against_pinocchio<R: Variants<N>, const N: usize>(stem: &str) -> f64 {
    let fixture = Fixture::load(stem);
    let names = |prefix: &str| {
        (1..=N)
            .map(move |i| format!("{prefix}{i}"))
            .collect::<Vec<_>>()
    };
    let keys = |keys: &[&str]| keys.iter().map(|k| format!("pin_{k}")).collect::<Vec<_>>();
    let groups = [
        keys(&["fx", "fy", "fz"]),
        keys(&["tx", "ty", "tz"]),
        keys(&["gfx", "gfy", "gfz"]),
        keys(&["gtx", "gty", "gtz"]),
        names("pin_tau"),
    ];
    let mut scale = [0.0f64; 5];
    let mut error = [0.0f64; 5];
    for row in &fixture.rows {
        let state = |prefix: &str| -> [f32; N] {
            let v: [f64; N] = fixture.columns(row, names(prefix)).try_into().unwrap();
            v.map(|x| x as f32)
        };
        let (wrench, tau) = R::one_pass_f32(&state("q"), &state("qd"), &state("qdd"));
        let gravity = R::gravity_f32(&state("q"));
        let ours: [Vec<f32>; 5] = [
            wrench[..3].to_vec(),
            wrench[3..].to_vec(),
            gravity[..3].to_vec(),
            gravity[3..].to_vec(),
            tau.to_vec(),
        ];
        for g in 0..5 {
            for (a, e) in ours[g].iter().zip(fixture.columns(row, groups[g].clone())) {
                scale[g] = scale[g].max(e.abs());
                error[g] = error[g].max((f64::from(*a) - e).abs());
            }
        }
    }
    let relative = (0..5)
        .map(|g| error[g] / scale[g].max(1e-9))
        .fold(0.0, f64::max);
    println!("{stem}: f32 error at most {relative:.2e} of each quantity's scale");
    relative
}

#[test]
fn f32_agrees_with_pinocchio_within_single_precision() {
    // f32's epsilon is 1.2e-7: rounding the state alone moves a 2 m arm's end by about 1e-7
    // of its reach, and a few hundred operations accumulate a few times that.
    for relative in [
        f32_against_pinocchio::<KukaKr1000Titan, 6>("kuka_kr1000"),
        f32_against_pinocchio::<FrankaPanda, 7>("franka_panda"),
        f32_against_pinocchio::<StanfordArm, 6>("stanford_arm"),
        f32_against_pinocchio::<RandomRobot1, 1>("random/random_robot_1"),
        f32_against_pinocchio::<RandomRobot2, 2>("random/random_robot_2"),
        f32_against_pinocchio::<RandomRobot3, 3>("random/random_robot_3"),
        f32_against_pinocchio::<RandomRobot4, 5>("random/random_robot_4"),
        f32_against_pinocchio::<RandomRobot5, 8>("random/random_robot_5"),
        f32_against_pinocchio::<RandomRobot6, 12>("random/random_robot_6"),
    ] {
        assert!(relative < 2e-6, "{relative:e}");
        assert!(
            relative > 1e-9,
            "an f32 result this close is f64 in disguise: {relative:e}"
        );
    }
}
