//! Calls one generated KUKA function many times, for instruction counting under valgrind
//! (`benches/run.sh` runs it twice and takes the difference, so start-up cost cancels).
//!
//! `count_instructions <function> <calls>`, function one of base_wrench, joint_torques,
//! gravity_wrench, base_wrench_and_joint_torques; or, for what is not generated code,
//! monitor_update and joint_monitor_update (one sample of each monitor, as in
//! `benches/collision.rs`), runtime_base_wrench and runtime_mass_matrix (the runtime model).

use dh_dynamics::{
    CollisionMonitor, JointFriction, JointMonitor, JointMonitorConfig, MonitorConfig,
    RobotDynamics, RuntimeRobot,
};
use std::hint::black_box;

dh_dynamics::dh_robot!("robots/kuka_kr1000.yaml");

/// Calls `update` `calls` times with the time advancing 1 ms per call.
fn each_millisecond(calls: usize, mut update: impl FnMut(f64) -> bool) -> f64 {
    let mut accepted = 0.0;
    for call in 0..calls {
        accepted += f64::from(u8::from(update(1e-3 * (call + 1) as f64)));
    }
    accepted
}

/// The monitors and the runtime model, on one state.
fn not_generated(function: &str, calls: usize) -> Option<f64> {
    let q = [0.3, -0.4, 0.6, 0.2, 0.5, -0.3];
    let (qd, qdd) = (
        [0.5, -0.3, 0.2, 0.8, -0.6, 1.0],
        [1.0, 0.5, -1.5, 2.0, 0.3, -0.7],
    );
    let robot = KukaKr1000Titan;
    Some(match function {
        "monitor_update" => {
            let config = MonitorConfig {
                combined_threshold: 0.85,
                ..MonitorConfig::default()
            };
            let mut m = CollisionMonitor::new(robot, config).ok()?;
            m.tare([(&KukaKr1000Titan::gravity_wrench(&q), &q)]).ok()?;
            let raw = KukaKr1000Titan::base_wrench(&q, &qd, &qdd);
            each_millisecond(calls, |t| {
                black_box(m.update(t, black_box(&raw), black_box(&q), &qd, &qdd)).is_ok()
            })
        }
        "joint_monitor_update" => {
            let friction = JointFriction::new([40.0; 6], [60.0; 6], 0.01).ok()?;
            let config = JointMonitorConfig::default();
            let mut m = JointMonitor::new(robot, config, friction).ok()?;
            let tau = KukaKr1000Titan::joint_torques(&q, &qd, &qdd);
            each_millisecond(calls, |t| {
                black_box(m.update(t, black_box(&q), black_box(&qd), black_box(&tau))).is_ok()
            })
        }
        "runtime_base_wrench" | "runtime_mass_matrix" => {
            let model = dh_dynamics::Robot::from_path("robots/kuka_kr1000.yaml").ok()?;
            let runtime = RuntimeRobot::<6>::new(model).ok()?;
            let mut sink = 0.0;
            for _ in 0..calls {
                sink += match function {
                    "runtime_base_wrench" => {
                        let w = runtime.base_wrench(black_box(&q), &qd, &qdd);
                        w.to_array().iter().sum::<f64>()
                    }
                    _ => runtime.mass_matrix(black_box(&q)).iter().flatten().sum(),
                };
            }
            sink
        }
        _ => return None,
    })
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (Some(function), Some(calls)) = (
        args.get(1),
        args.get(2).and_then(|c| c.parse::<usize>().ok()),
    ) else {
        eprintln!("usage: count_instructions <function> <calls>");
        std::process::exit(2);
    };
    if let Some(sink) = not_generated(function, calls) {
        black_box(sink);
        return;
    }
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
