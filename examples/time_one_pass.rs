//! Times the generated one pass (`base_wrench_and_joint_torques`) the way
//! `benches/pinocchio/rnea_bench.cpp` times Pinocchio's `rnea`: the best of 7 runs of 2e6
//! calls over 64 states, ns per call. `benches/run.sh` runs the two in turn, robot by robot,
//! so that each ratio compares timings taken seconds apart on a machine whose speed drifts.
//!
//! `time_one_pass <stem> [--joint-space | --copies]`, stem one of the robots in robots/ or
//! benches/robots/: prints the one pass's ns, and with `--joint-space` those of `mass_matrix`
//! and `forward_dynamics` after it, timed the same way as Pinocchio's `crba` and `aba`. With
//! `--copies`, the one pass's two compiled copies instead (`dh_dynamics::dispatch`): the
//! baseline target's and the AVX2 one ("-" without AVX2), one after the other.

use dh_dynamics::{dispatch, RobotDynamics};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use std::time::Instant;

dh_dynamics::dh_robot!("robots/kuka_kr1000.yaml");
dh_dynamics::dh_robot!("robots/franka_panda.yaml");
dh_dynamics::dh_robot!("robots/stanford_arm.yaml");
dh_dynamics::dh_robot!("benches/robots/chain_2.yaml");
dh_dynamics::dh_robot!("benches/robots/chain_6.yaml");
dh_dynamics::dh_robot!("benches/robots/chain_12.yaml");
dh_dynamics::dh_robot!("benches/robots/chain_24.yaml");
dh_dynamics::dh_robot!("benches/robots/chain_48.yaml");

/// Best of 7 runs of 2e6 calls of `call` over 64 states, ns per call.
fn best_of_seven<T>(mut call: impl FnMut(usize) -> T) -> f64 {
    let calls = 2_000_000;
    let mut best = f64::INFINITY;
    for _ in 0..7 {
        let start = Instant::now();
        for i in 0..calls {
            // The whole result is observed, so nothing of the call is dead code.
            black_box(call(i & 63));
        }
        best = best.min(start.elapsed().as_nanos() as f64 / calls as f64);
    }
    best
}

/// 64 random states (q, qd, qdd), the same for every function timed.
#[allow(clippy::type_complexity)]
fn random_states<const N: usize>() -> (Vec<[f64; N]>, Vec<[f64; N]>, Vec<[f64; N]>) {
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    let mut states = |r: f64| -> Vec<[f64; N]> {
        (0..64)
            .map(|_| std::array::from_fn(|_| rng.random_range(-r..r)))
            .collect()
    };
    (states(3.0), states(2.0), states(5.0))
}

/// The one pass, and with `joint_space` also `mass_matrix` and `forward_dynamics` (the latter
/// on the torques of the states' accelerations, as the Pinocchio side's `aba`).
fn time<R: RobotDynamics<N>, const N: usize>(robot: R, joint_space: bool) -> Vec<f64> {
    let (q, qd, qdd) = random_states::<N>();
    let mut ns = vec![best_of_seven(|k| {
        robot.base_wrench_and_joint_torques(black_box(&q[k]), black_box(&qd[k]), black_box(&qdd[k]))
    })];
    if joint_space {
        let tau: Vec<[f64; N]> = (0..64)
            .map(|k| robot.joint_torques(&q[k], &qd[k], &qdd[k]))
            .collect();
        ns.push(best_of_seven(|k| robot.mass_matrix(black_box(&q[k]))));
        ns.push(best_of_seven(|k| {
            robot.forward_dynamics(black_box(&q[k]), black_box(&qd[k]), black_box(&tau[k]))
        }));
    }
    ns
}

/// The one pass's baseline copy and its AVX2 copy (`None` without AVX2), timed as above.
fn time_copies<B, const N: usize>() -> (f64, Option<f64>)
where
    B: for<'a> dispatch::Compiled<(&'a [f64; N], &'a [f64; N], &'a [f64; N])>,
{
    let (q, qd, qdd) = random_states::<N>();
    let args = |k: usize| (black_box(&q[k]), black_box(&qd[k]), black_box(&qdd[k]));
    let baseline = best_of_seven(|k| dispatch::baseline_copy::<B, _>(args(k)));
    let avx2 = dispatch::avx2_copy::<B, _>(args(0))
        .is_some()
        .then(|| best_of_seven(|k| dispatch::avx2_copy::<B, _>(args(k))));
    (baseline, avx2)
}

fn main() {
    let stem = std::env::args().nth(1).unwrap_or_default();
    let joint_space = std::env::args().nth(2).as_deref() == Some("--joint-space");
    if std::env::args().nth(2).as_deref() == Some("--copies") {
        let (baseline, avx2) = match stem.as_str() {
            "kuka_kr1000" => time_copies::<__KukaKr1000TitanBaseWrenchAndJointTorques, 6>(),
            "franka_panda" => time_copies::<__FrankaPandaBaseWrenchAndJointTorques, 7>(),
            "stanford_arm" => time_copies::<__StanfordArmBaseWrenchAndJointTorques, 6>(),
            "chain_2" => time_copies::<__Chain2BaseWrenchAndJointTorques, 2>(),
            "chain_6" => time_copies::<__Chain6BaseWrenchAndJointTorques, 6>(),
            "chain_12" => time_copies::<__Chain12BaseWrenchAndJointTorques, 12>(),
            "chain_24" => time_copies::<__Chain24BaseWrenchAndJointTorques, 24>(),
            "chain_48" => time_copies::<__Chain48BaseWrenchAndJointTorques, 48>(),
            _ => {
                eprintln!("usage: time_one_pass <robot stem> --copies; unknown: {stem:?}");
                std::process::exit(2);
            }
        };
        let avx2 = avx2.map_or("-".to_owned(), |t| format!("{t:.2}"));
        println!("{baseline:.2} {avx2}");
        return;
    }
    let ns = match stem.as_str() {
        "kuka_kr1000" => time(KukaKr1000Titan, joint_space),
        "franka_panda" => time(FrankaPanda, joint_space),
        "stanford_arm" => time(StanfordArm, joint_space),
        "chain_2" => time(Chain2, joint_space),
        "chain_6" => time(Chain6, joint_space),
        "chain_12" => time(Chain12, joint_space),
        "chain_24" => time(Chain24, joint_space),
        "chain_48" => time(Chain48, joint_space),
        _ => {
            eprintln!("usage: time_one_pass <robot stem> [--joint-space]; unknown: {stem:?}");
            std::process::exit(2);
        }
    };
    let ns: Vec<String> = ns.iter().map(|t| format!("{t:.2}")).collect();
    println!("{}", ns.join(" "));
}
