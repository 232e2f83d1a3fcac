//! Calls one generated KUKA function many times, for instruction counting under valgrind
//! (`benches/run.sh` runs it twice and takes the difference, so start-up cost cancels).
//!
//! `count_instructions <function> <calls>`, function one of base_wrench, joint_torques,
//! gravity_wrench, base_wrench_and_joint_torques.

use std::hint::black_box;

dh_dynamics::dh_robot!("robots/kuka_kr1000.yaml");

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (Some(function), Some(calls)) = (
        args.get(1),
        args.get(2).and_then(|c| c.parse::<usize>().ok()),
    ) else {
        eprintln!("usage: count_instructions <function> <calls>");
        std::process::exit(2);
    };
    // Angles spread over all quadrants, as in the criterion benchmark.
    let states: Vec<[f64; 6]> = (0..64)
        .map(|k| std::array::from_fn(|i| ((k * 7 + i * 13) % 64) as f64 * 0.1 - 3.2))
        .collect();
    let mut sink = 0.0;
    for call in 0..calls {
        let (q, qd, qdd) = (
            black_box(&states[call & 63]),
            black_box(&states[(call + 5) & 63]),
            black_box(&states[(call + 9) & 63]),
        );
        // Every output is consumed, so the compiler cannot drop any of the work.
        let all = |w: dh_dynamics::Wrench| w.to_array().iter().sum::<f64>();
        sink += match function.as_str() {
            "base_wrench" => all(KukaKr1000Titan::base_wrench(q, qd, qdd)),
            "joint_torques" => KukaKr1000Titan::joint_torques(q, qd, qdd).iter().sum(),
            "gravity_wrench" => all(KukaKr1000Titan::gravity_wrench(q)),
            "base_wrench_and_joint_torques" => {
                let (w, tau) = KukaKr1000Titan::base_wrench_and_joint_torques(q, qd, qdd);
                all(w) + tau.iter().sum::<f64>()
            }
            other => {
                eprintln!("unknown function {other}");
                std::process::exit(2);
            }
        };
    }
    black_box(sink);
}
