"""The Python module's speed on the Panda (robots/franka_panda.yaml): batched `joint_torques`
over 100,000 random states, against a Python loop over Pinocchio's `rnea` on the same states
(the robot file mapped to Pinocchio by validation/engines.py), and against the runtime model's
own Rust speed (`RuntimeRobot::<7>::joint_torques` in a plain loop, model/examples/
runtime_speed.rs, built here with cargo). The batch is timed on one thread and split over the
default threads (`dh_dynamics.threads()`). Results are checked against Pinocchio's first.

Prints a Markdown section for BENCHMARKS.md (benches/run.sh puts it there):

    python python/bench.py [--states 100000] [--runs 5]

Goals (issue 39): per state, batched joint_torques at least 10x faster than the Pinocchio loop
and within 2x of the runtime model's Rust speed.
"""

import argparse
import os
import pathlib
import platform
import subprocess
import sys
import time

import numpy as np
import pinocchio as pin

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "validation"))

import dh_dynamics as dh  # noqa: E402
import robot_file  # noqa: E402
from engines import PinocchioRobot  # noqa: E402

PANDA = ROOT / "robots" / "franka_panda.yaml"


def best_seconds(function, runs):
    """The best wall time and the best CPU time of this thread over `runs` calls, s."""
    wall = cpu = float("inf")
    for _ in range(runs):
        start, start_cpu = time.perf_counter(), time.thread_time()
        function()
        wall = min(wall, time.perf_counter() - start)
        cpu = min(cpu, time.thread_time() - start_cpu)
    return wall, cpu


def rust_ns(states, runs):
    """Wall and CPU ns per state of the runtime model in Rust, by its example (a release build)."""
    command = ["cargo", "run", "-q", "--release", "-p", "dh-model", "--example", "runtime_speed", "--",
               str(PANDA), str(states), str(runs)]
    out = subprocess.run(command, cwd=ROOT, check=True, capture_output=True, text=True, env=os.environ)
    wall, cpu = out.stdout.split()
    return float(wall), float(cpu)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--states", type=int, default=100_000)
    parser.add_argument("--runs", type=int, default=5)
    args = parser.parse_args()
    n = 7
    rng = np.random.default_rng(1)
    q, qd, qdd = rng.uniform(-2.0, 2.0, (3, args.states, n))

    robot = dh.Robot(PANDA)
    reference = PinocchioRobot(robot_file.load(PANDA))
    model, data = reference.model, reference.data

    def pinocchio_loop():
        return [pin.rnea(model, data, q[k], qd[k], qdd[k]) for k in range(args.states)]

    def batched():
        return robot.joint_torques(q, qd, qdd)

    ours = batched()
    theirs = np.array(pinocchio_loop())
    error = float(np.max(np.abs(ours - theirs)) / max(1.0, np.max(np.abs(theirs))))
    assert error < 1e-9, f"joint_torques and Pinocchio's rnea differ by {error:.2e}"

    per_state = 1e9 / args.states
    dh.set_threads(1)
    batched_wall, batched_cpu = (t * per_state for t in best_seconds(batched, args.runs))
    dh.set_threads(None)
    threads = dh.threads()
    threaded_wall, _ = (t * per_state for t in best_seconds(batched, args.runs))
    loop_wall, loop_cpu = (t * per_state for t in best_seconds(pinocchio_loop, max(1, args.runs // 2)))
    native_wall, native_cpu = rust_ns(args.states, args.runs)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")

    print("## Python (`python/bench.py`, the Panda)\n")
    print(f"Per state, ns, best of {args.runs} passes over {args.states:,} random states (numpy {np.__version__}, "
          f"Pinocchio {pin.__version__}, Python {platform.python_version()}; load average {load:.1f} on "
          f"{os.cpu_count()} cores); `joint_torques` checked against Pinocchio's `rnea` first (agree to "
          f"{error:.0e} of scale). The Pinocchio loop is Python calling `pinocchio.rnea(model, data, q[k], "
          "qd[k], qdd[k])` per state; the runtime model in Rust is `RuntimeRobot::<7>::joint_torques` in a "
          "plain loop (`model/examples/runtime_speed.rs`). CPU time is the calling thread's (what waiting for "
          "a core on a loaded machine does not inflate): the goals' ratios are taken from it, one thread on "
          "each side; wall time beside it, and for the batch split over the default threads.\n")
    print("| what | CPU ns per state | wall ns per state | ratio (CPU) |")
    print("| --- | --- | --- | --- |")
    print(f"| `dh_dynamics` batched `joint_torques` ((k, 7) arrays), one thread | {batched_cpu:.1f} | "
          f"{batched_wall:.1f} | |")
    print(f"| the same, split over {threads} threads (the default) | | {threaded_wall:.1f} | "
          f"{batched_wall / threaded_wall:.2f}x faster than one thread (wall) |")
    print(f"| Python loop over `pinocchio.rnea` | {loop_cpu:.1f} | {loop_wall:.1f} | "
          f"{loop_cpu / batched_cpu:.1f}x the batch's time (goal: 10x or more) |")
    print(f"| runtime model in Rust, one thread | {native_cpu:.1f} | {native_wall:.1f} | the batch takes "
          f"{batched_cpu / native_cpu:.2f}x its time (goal: within 2x) |")
    print()


if __name__ == "__main__":
    main()
