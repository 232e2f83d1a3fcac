//! ns per state of the runtime model's `joint_torques` (`RuntimeRobot<N>`, the trait's method)
//! over a batch of random states, in a plain loop: the Rust speed that the Python module's
//! batched calls are measured against (`python/bench.py`).
//!
//!     cargo run --release -p dh-model --example runtime_speed -- robots/franka_panda.yaml [states] [runs]
//!
//! Prints the best of `runs` (default 5) passes over `states` (default 100000), ns per state:
//! wall time, then the thread's CPU time (Linux: `/proc/thread-self/schedstat`; elsewhere the
//! wall time again), which time spent waiting for a core on a loaded machine does not inflate.

use dh_core::RobotDynamics;
use dh_model::{Robot, RuntimeRobot};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use std::time::Instant;

/// The calling thread's CPU time, ns, where the system tells it.
fn thread_cpu_ns() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    text.split_whitespace().next()?.parse().ok()
}

/// Best wall and CPU ns per state.
fn best_ns<const N: usize>(robot: Robot, states: usize, runs: usize) -> Result<(f64, f64), String> {
    let model = RuntimeRobot::<N>::new(robot).map_err(|e| e.to_string())?;
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut draw = || -> Vec<[f64; N]> {
        (0..states)
            .map(|_| core::array::from_fn(|_| rng.random_range(-2.0..2.0)))
            .collect()
    };
    let (q, qd, qdd) = (draw(), draw(), draw());
    let mut out = vec![[0.0; N]; states];
    let (mut wall, mut cpu) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..runs {
        let (start, start_cpu) = (Instant::now(), thread_cpu_ns());
        for (tau, ((q, qd), qdd)) in out.iter_mut().zip(q.iter().zip(&qd).zip(&qdd)) {
            *tau = model.joint_torques(black_box(q), qd, qdd);
        }
        black_box(&out);
        let elapsed = start.elapsed().as_secs_f64() * 1e9;
        let used = match (start_cpu, thread_cpu_ns()) {
            (Some(a), Some(b)) => (b - a) as f64,
            _ => elapsed,
        };
        wall = wall.min(elapsed / states as f64);
        cpu = cpu.min(used / states as f64);
    }
    Ok((wall, cpu))
}

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let path = args
        .first()
        .ok_or("usage: runtime_speed ROBOT [states] [runs]")?;
    let number = |i: usize, default: usize| -> Result<usize, String> {
        args.get(i).map_or(Ok(default), |a| {
            a.parse().map_err(|e| format!("`{a}`: {e}"))
        })
    };
    let (states, runs) = (number(1, 100_000)?, number(2, 5)?);
    let robot = Robot::from_path(path).map_err(|e| e.to_string())?;
    let (wall, cpu) = match robot.dof() {
        6 => best_ns::<6>(robot, states, runs)?,
        7 => best_ns::<7>(robot, states, runs)?,
        dof => return Err(format!("{path}: {dof} joints; this example times 6 or 7")),
    };
    println!("{wall:.1} {cpu:.1}");
    Ok(())
}
