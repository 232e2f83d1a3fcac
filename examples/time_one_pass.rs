//! Times the generated one pass (`base_wrench_and_joint_torques`) the way
//! `benches/pinocchio/rnea_bench.cpp` times Pinocchio's `rnea`: the best of 7 runs of 2e6
//! calls over 64 states, ns per call. `benches/run.sh` runs the two in turn, robot by robot,
//! so that each ratio compares timings taken seconds apart on a machine whose speed drifts.
//!
//! `time_one_pass <stem>`, stem one of the robots in robots/ or benches/robots/.

use dh_dynamics::RobotDynamics;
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

fn best_of_seven<R: RobotDynamics<N>, const N: usize>(robot: R) -> f64 {
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    let mut states = |r: f64| -> Vec<[f64; N]> {
        (0..64)
            .map(|_| std::array::from_fn(|_| rng.random_range(-r..r)))
            .collect()
    };
    let (q, qd, qdd) = (states(3.0), states(2.0), states(5.0));
    let calls = 2_000_000;
    let mut best = f64::INFINITY;
    for _ in 0..7 {
        let start = Instant::now();
        for i in 0..calls {
            let k = i & 63;
            // The whole result is observed, so nothing of the pass is dead code.
            black_box(robot.base_wrench_and_joint_torques(
                black_box(&q[k]),
                black_box(&qd[k]),
                black_box(&qdd[k]),
            ));
        }
        best = best.min(start.elapsed().as_nanos() as f64 / calls as f64);
    }
    best
}

fn main() {
    let stem = std::env::args().nth(1).unwrap_or_default();
    let ns = match stem.as_str() {
        "kuka_kr1000" => best_of_seven(KukaKr1000Titan),
        "franka_panda" => best_of_seven(FrankaPanda),
        "stanford_arm" => best_of_seven(StanfordArm),
        "chain_2" => best_of_seven(Chain2),
        "chain_6" => best_of_seven(Chain6),
        "chain_12" => best_of_seven(Chain12),
        "chain_24" => best_of_seven(Chain24),
        "chain_48" => best_of_seven(Chain48),
        _ => {
            eprintln!("usage: time_one_pass <robot stem>; unknown: {stem:?}");
            std::process::exit(2);
        }
    };
    println!("{ns:.2}");
}
