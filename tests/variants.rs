//! The f32 and batch variants (`dh_robot!(path, f32, batch)`): batches bit for bit the f64
//! functions on every lane (the path this CPU takes, and the baseline and AVX2 bodies
//! directly, each against the f64 body of the same copy: the AVX2 copies fuse multiply-adds,
//! the baseline ones do not), the fused copies against the unfused ones, f32 against Pinocchio's values within single precision, on the robots of robots/ and the random robots (every convention, unit and
//! joint type).

mod support;
use support::Fixture;

use dh_dynamics::{dispatch, Lanes, RobotDynamics};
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
    /// The two compiled bodies behind each f64 Newton-Euler function (the build's target and,
    /// where the CPU has it, AVX2), called directly: per path, every output of the one pass,
    /// the joint torques, the gravity wrench, the payload one pass, the mass matrix, the bias
    /// torques and the forward dynamics in turn. (`base_wrench`
    /// is the one pass's wrench on robots where that costs nothing more, so it has no bodies
    /// of its own to call.)
    fn f64_paths(
        q: &[f64; N],
        qd: &[f64; N],
        qdd: &[f64; N],
        payload: &dh_dynamics::Payload,
    ) -> Vec<Vec<f64>>;
}

/// Every output of the f64 functions compared, in the order of `Variants::f64_paths`.
fn f64_outputs<const N: usize>(
    one_pass: (dh_dynamics::Wrench, [f64; N]),
    torques: [f64; N],
    gravity: dh_dynamics::Wrench,
    carrying: (dh_dynamics::Wrench, [f64; N]),
    joint_space: ([[f64; N]; N], [f64; N], [f64; N]),
) -> Vec<f64> {
    let (mass_matrix, bias, accelerations) = joint_space;
    let mut all: Vec<f64> = mass_matrix.iter().flatten().copied().collect();
    all.extend(bias);
    all.extend(accelerations);
    for (wrench, tau) in [one_pass, carrying] {
        all.extend(wrench_array(&wrench));
        all.extend(tau);
    }
    all.extend(torques);
    all.extend(wrench_array(&gravity));
    all
}

macro_rules! variants {
    ($($robot:ident: $n:literal, $bodies:ident),*) => {$(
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
                type Body = $bodies::BaseWrenchAndJointTorquesBatch<4>;
                let mut results = vec![dispatch::baseline_copy::<Body, _>((q, qd, qdd))];
                results.extend(dispatch::avx2_copy::<Body, _>((q, qd, qdd)));
                results
            }
            fn f64_paths(q: &[f64; $n], qd: &[f64; $n], qdd: &[f64; $n], p: &dh_dynamics::Payload)
                -> Vec<Vec<f64>> {
                use $bodies::*;
                let baseline = f64_outputs(
                    dispatch::baseline_copy::<BaseWrenchAndJointTorques, _>((q, qd, qdd)),
                    dispatch::baseline_copy::<JointTorques, _>((q, qd, qdd)),
                    dispatch::baseline_copy::<GravityWrench, _>((q,)),
                    dispatch::baseline_copy::<BaseWrenchAndJointTorquesWithPayload, _>((q, qd, qdd, p)),
                    (
                        dispatch::baseline_copy::<MassMatrix, _>((q,)),
                        dispatch::baseline_copy::<BiasTorques, _>((q, qd)),
                        // Any torques do: the joint accelerations' values stand in for them.
                        dispatch::baseline_copy::<ForwardDynamics, _>((q, qd, qdd)),
                    ),
                );
                let wide = (|| {
                    Some(f64_outputs(
                        dispatch::avx2_copy::<BaseWrenchAndJointTorques, _>((q, qd, qdd))?,
                        dispatch::avx2_copy::<JointTorques, _>((q, qd, qdd))?,
                        dispatch::avx2_copy::<GravityWrench, _>((q,))?,
                        dispatch::avx2_copy::<BaseWrenchAndJointTorquesWithPayload, _>((q, qd, qdd, p))?,
                        (
                            dispatch::avx2_copy::<MassMatrix, _>((q,))?,
                            dispatch::avx2_copy::<BiasTorques, _>((q, qd))?,
                            dispatch::avx2_copy::<ForwardDynamics, _>((q, qd, qdd))?,
                        ),
                    ))
                })();
                let mut results = vec![baseline];
                results.extend(wide);
                results
            }
        }
    )*};
}

variants!(
    KukaKr1000Titan: 6, kuka, FrankaPanda: 7, panda, StanfordArm: 6, stanford,
    RandomRobot1: 1, random_1, RandomRobot2: 2, random_2, RandomRobot3: 3, random_3,
    RandomRobot4: 5, random_4, RandomRobot5: 8, random_5, RandomRobot6: 12, random_6
);

/// Each robot's bodies compiled twice (`dh_dynamics::dispatch`), under short names: the
/// generated types are `__<Robot><Function>`.
macro_rules! bodies {
    ($($module:ident: $($long:ident as $short:ident),*;)*) => {$(
        mod $module {
            pub(super) use super::{$($long as $short),*};
        }
    )*};
}

bodies! {
    kuka:
        __KukaKr1000TitanBaseWrenchAndJointTorques as BaseWrenchAndJointTorques,
        __KukaKr1000TitanJointTorques as JointTorques,
        __KukaKr1000TitanGravityWrench as GravityWrench,
        __KukaKr1000TitanBaseWrenchAndJointTorquesWithPayload as BaseWrenchAndJointTorquesWithPayload,
        __KukaKr1000TitanBaseWrenchAndJointTorquesBatch as BaseWrenchAndJointTorquesBatch,
        __KukaKr1000TitanMassMatrix as MassMatrix,
        __KukaKr1000TitanBiasTorques as BiasTorques,
        __KukaKr1000TitanForwardDynamics as ForwardDynamics;
    panda:
        __FrankaPandaBaseWrenchAndJointTorques as BaseWrenchAndJointTorques,
        __FrankaPandaJointTorques as JointTorques,
        __FrankaPandaGravityWrench as GravityWrench,
        __FrankaPandaBaseWrenchAndJointTorquesWithPayload as BaseWrenchAndJointTorquesWithPayload,
        __FrankaPandaBaseWrenchAndJointTorquesBatch as BaseWrenchAndJointTorquesBatch,
        __FrankaPandaMassMatrix as MassMatrix,
        __FrankaPandaBiasTorques as BiasTorques,
        __FrankaPandaForwardDynamics as ForwardDynamics;
    stanford:
        __StanfordArmBaseWrenchAndJointTorques as BaseWrenchAndJointTorques,
        __StanfordArmJointTorques as JointTorques,
        __StanfordArmGravityWrench as GravityWrench,
        __StanfordArmBaseWrenchAndJointTorquesWithPayload as BaseWrenchAndJointTorquesWithPayload,
        __StanfordArmBaseWrenchAndJointTorquesBatch as BaseWrenchAndJointTorquesBatch,
        __StanfordArmMassMatrix as MassMatrix,
        __StanfordArmBiasTorques as BiasTorques,
        __StanfordArmForwardDynamics as ForwardDynamics;
    random_1:
        __RandomRobot1BaseWrenchAndJointTorques as BaseWrenchAndJointTorques,
        __RandomRobot1JointTorques as JointTorques,
        __RandomRobot1GravityWrench as GravityWrench,
        __RandomRobot1BaseWrenchAndJointTorquesWithPayload as BaseWrenchAndJointTorquesWithPayload,
        __RandomRobot1BaseWrenchAndJointTorquesBatch as BaseWrenchAndJointTorquesBatch,
        __RandomRobot1MassMatrix as MassMatrix,
        __RandomRobot1BiasTorques as BiasTorques,
        __RandomRobot1ForwardDynamics as ForwardDynamics;
    random_2:
        __RandomRobot2BaseWrenchAndJointTorques as BaseWrenchAndJointTorques,
        __RandomRobot2JointTorques as JointTorques,
        __RandomRobot2GravityWrench as GravityWrench,
        __RandomRobot2BaseWrenchAndJointTorquesWithPayload as BaseWrenchAndJointTorquesWithPayload,
        __RandomRobot2BaseWrenchAndJointTorquesBatch as BaseWrenchAndJointTorquesBatch,
        __RandomRobot2MassMatrix as MassMatrix,
        __RandomRobot2BiasTorques as BiasTorques,
        __RandomRobot2ForwardDynamics as ForwardDynamics;
    random_3:
        __RandomRobot3BaseWrenchAndJointTorques as BaseWrenchAndJointTorques,
        __RandomRobot3JointTorques as JointTorques,
        __RandomRobot3GravityWrench as GravityWrench,
        __RandomRobot3BaseWrenchAndJointTorquesWithPayload as BaseWrenchAndJointTorquesWithPayload,
        __RandomRobot3BaseWrenchAndJointTorquesBatch as BaseWrenchAndJointTorquesBatch,
        __RandomRobot3MassMatrix as MassMatrix,
        __RandomRobot3BiasTorques as BiasTorques,
        __RandomRobot3ForwardDynamics as ForwardDynamics;
    random_4:
        __RandomRobot4BaseWrenchAndJointTorques as BaseWrenchAndJointTorques,
        __RandomRobot4JointTorques as JointTorques,
        __RandomRobot4GravityWrench as GravityWrench,
        __RandomRobot4BaseWrenchAndJointTorquesWithPayload as BaseWrenchAndJointTorquesWithPayload,
        __RandomRobot4BaseWrenchAndJointTorquesBatch as BaseWrenchAndJointTorquesBatch,
        __RandomRobot4MassMatrix as MassMatrix,
        __RandomRobot4BiasTorques as BiasTorques,
        __RandomRobot4ForwardDynamics as ForwardDynamics;
    random_5:
        __RandomRobot5BaseWrenchAndJointTorques as BaseWrenchAndJointTorques,
        __RandomRobot5JointTorques as JointTorques,
        __RandomRobot5GravityWrench as GravityWrench,
        __RandomRobot5BaseWrenchAndJointTorquesWithPayload as BaseWrenchAndJointTorquesWithPayload,
        __RandomRobot5BaseWrenchAndJointTorquesBatch as BaseWrenchAndJointTorquesBatch,
        __RandomRobot5MassMatrix as MassMatrix,
        __RandomRobot5BiasTorques as BiasTorques,
        __RandomRobot5ForwardDynamics as ForwardDynamics;
    random_6:
        __RandomRobot6BaseWrenchAndJointTorques as BaseWrenchAndJointTorques,
        __RandomRobot6JointTorques as JointTorques,
        __RandomRobot6GravityWrench as GravityWrench,
        __RandomRobot6BaseWrenchAndJointTorquesWithPayload as BaseWrenchAndJointTorquesWithPayload,
        __RandomRobot6BaseWrenchAndJointTorquesBatch as BaseWrenchAndJointTorquesBatch,
        __RandomRobot6MassMatrix as MassMatrix,
        __RandomRobot6BiasTorques as BiasTorques,
        __RandomRobot6ForwardDynamics as ForwardDynamics;
}

fn wrench_array(w: &dh_dynamics::Wrench) -> [f64; 6] {
    [
        w.force.x, w.force.y, w.force.z, w.moment.x, w.moment.y, w.moment.z,
    ]
}

fn bits<const M: usize>(values: &[f64; M]) -> [u64; M] {
    values.map(f64::to_bits)
}

/// The one pass's wrench and torques among a path's outputs (`f64_outputs`' order).
fn one_pass_of<const N: usize>(path: &[f64]) -> ([f64; 6], [f64; N]) {
    let start = N * N + 2 * N;
    let wrench = path[start..start + 6].try_into().unwrap();
    let tau = path[start + 6..start + 6 + N].try_into().unwrap();
    (wrench, tau)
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
        assert_eq!(paths.len(), if dispatch::avx2() { 2 } else { 1 });
        let payload = dh_dynamics::Payload::default();
        for k in 0..8 {
            // Each copy of the batch against the f64 body compiled the same way.
            let f64_paths = R::f64_paths(&q[k], &qd[k], &qdd[k], &payload);
            if k < 4 {
                for ((w, tau_path), f64_path) in paths.iter().zip(&f64_paths) {
                    let (wrench, tau) = one_pass_of::<N>(f64_path);
                    assert_eq!(bits(&Lanes::scatter(w)[k]), bits(&wrench));
                    assert_eq!(bits(&Lanes::scatter(tau_path)[k]), bits(&tau));
                }
            }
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
                assert_eq!(bits(&Lanes::scatter(&w4)[k]), bits(&wrench));
                assert_eq!(bits(&Lanes::scatter(&tau4)[k]), bits(&tau));
                assert_eq!(
                    bits(&Lanes::scatter(&base4)[k]),
                    bits(&wrench_array(&robot.base_wrench(&q[k], &qd[k], &qdd[k])))
                );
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

/// `check::<Robot, DOF>()` for every robot this file generates.
macro_rules! on_every_robot {
    ($check:ident) => {
        $check::<KukaKr1000Titan, 6>();
        $check::<FrankaPanda, 7>();
        $check::<StanfordArm, 6>();
        $check::<RandomRobot1, 1>();
        $check::<RandomRobot2, 2>();
        $check::<RandomRobot3, 3>();
        $check::<RandomRobot4, 5>();
        $check::<RandomRobot5, 8>();
        $check::<RandomRobot6, 12>();
    };
}

#[test]
fn batches_are_bit_for_bit_the_f64_functions() {
    on_every_robot!(batches_match);
}

/// The f64 functions' fused AVX2 bodies against their unfused baseline bodies, on random
/// states (angles beyond one turn, and now and then beyond the trigonometry kernel's range)
/// with a payload: within `FUSION_TOLERANCE` of each function's largest output, and not bit
/// for bit everywhere (the products are fused). The path this CPU takes (the public
/// function) gives the bits of the AVX2 body where the CPU has it, the baseline's otherwise.
/// Returns the largest difference relative to its function's largest output.
fn f64_paths_match<R: Variants<N>, const N: usize>() -> f64 {
    let robot = R::default();
    let mut rng = ChaCha8Rng::seed_from_u64(0xf64a);
    let payload = dh_dynamics::Payload::new(
        12.0,
        [0.02, -0.01, 0.08],
        [0.3, 0.25, 0.2, 0.01, 0.0, -0.02],
    )
    .expect("a physically possible payload");
    let (mut fused_differs, mut largest) = (false, 0.0f64);
    for round in 0..200 {
        let mut state = |r: f64| -> [f64; N] { std::array::from_fn(|_| rng.random_range(-r..r)) };
        let (mut q, qd, qdd) = (state(7.0), state(2.0), state(5.0));
        if round % 7 == 0 {
            q[N - 1] = -3.0e5;
        }
        let paths = R::f64_paths(&q, &qd, &qdd, &payload);
        assert_eq!(paths.len(), if dispatch::avx2() { 2 } else { 1 });
        let public = f64_outputs(
            robot.base_wrench_and_joint_torques(&q, &qd, &qdd),
            robot.joint_torques(&q, &qd, &qdd),
            robot.gravity_wrench(&q),
            robot.base_wrench_and_joint_torques_with_payload(&q, &qd, &qdd, &payload),
            (
                robot.mass_matrix(&q),
                robot.bias_torques(&q, &qd),
                robot.forward_dynamics(&q, &qd, &qdd),
            ),
        );
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        let taken = paths.last().expect("a baseline path");
        assert_eq!(bits(taken), bits(&public), "{} round {round}", robot.name());
        if let [baseline, fused] = &paths[..] {
            fused_differs |= bits(baseline) != bits(fused);
            let largest_of =
                |values: &[f64]| values.iter().fold(f64::MIN_POSITIVE, |m, v| m.max(v.abs()));
            for (range, name) in function_ranges::<N>() {
                let scale = largest_of(&fused[range.clone()]);
                for k in range.clone() {
                    let difference = match name {
                        // Accelerations are as sensitive as M(q) is ill-conditioned (a
                        // prismatic joint 300 km out, below): the torques their difference
                        // takes, M (a - a'), against the scale of M a, of the torques (`qdd`
                        // stands in for them) and of the bias torques: a backward error.
                        "forward dynamics" => {
                            let row = k - range.start;
                            let accelerations = &fused[range.clone()];
                            let torque: f64 = (0..N)
                                .map(|j| {
                                    fused[row * N + j]
                                        * (baseline[range.start + j] - accelerations[j])
                                })
                                .sum();
                            let inertial = largest_of(&fused[..N * N]) * largest_of(accelerations);
                            let bias = largest_of(&fused[N * N..N * N + N]);
                            torque.abs() / inertial.max(largest_of(&qdd)).max(bias)
                        }
                        _ => (baseline[k] - fused[k]).abs() / scale,
                    };
                    assert!(
                        difference <= FUSION_TOLERANCE,
                        "{} {name} round {round}: {difference:e}: {} against {}",
                        robot.name(),
                        baseline[k],
                        fused[k]
                    );
                    largest = largest.max(difference);
                }
            }
        }
    }
    assert!(
        fused_differs || !dispatch::avx2(),
        "{}: the AVX2 copy gave the baseline's bits on every state: nothing was fused",
        robot.name()
    );
    largest
}

/// How far a fused copy's output may be from the unfused one's, relative to the largest
/// output of its function: a few roundings of each operation's result, carried through the
/// recursion and, for the forward dynamics, through the mass matrix's solution.
const FUSION_TOLERANCE: f64 = 1e-12;

/// The ranges of `f64_outputs`' order that belong to one function each, with its name.
fn function_ranges<const N: usize>() -> Vec<(std::ops::Range<usize>, &'static str)> {
    let mut start = 0;
    let mut ranges = Vec::new();
    for (len, name) in [
        (N * N, "mass matrix"),
        (N, "bias torques"),
        (N, "forward dynamics"),
        (6, "one pass wrench"),
        (N, "one pass torques"),
        (6, "payload one pass wrench"),
        (N, "payload one pass torques"),
        (N, "joint torques"),
        (6, "gravity wrench"),
    ] {
        ranges.push((start..start + len, name));
        start += len;
    }
    ranges
}

#[test]
fn f64_fused_bodies_are_the_unfused_ones_within_rounding() {
    let mut largest: f64 = 0.0;
    let mut check = |difference: f64| largest = largest.max(difference);
    check(f64_paths_match::<KukaKr1000Titan, 6>());
    check(f64_paths_match::<FrankaPanda, 7>());
    check(f64_paths_match::<StanfordArm, 6>());
    check(f64_paths_match::<RandomRobot1, 1>());
    check(f64_paths_match::<RandomRobot2, 2>());
    check(f64_paths_match::<RandomRobot3, 3>());
    check(f64_paths_match::<RandomRobot4, 5>());
    check(f64_paths_match::<RandomRobot5, 8>());
    check(f64_paths_match::<RandomRobot6, 12>());
    eprintln!("largest fused-unfused difference, relative to scale: {largest:.2e}");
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
