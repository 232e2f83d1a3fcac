"""Which acceleration the simulated sensor's readings belong to (the bound on identifying from positions alone).

collision_data.py holds each drive torque over a 1 ms step and logs the sensor at the new
instant under the torque applied from there on: the acceleration just after the torque steps.
Positions sampled at that rate only give each step's mean acceleration: their second
difference is the mean of the accelerations just before and just after each instant. This
script measures both on the identification study's first simulated robot (masses, centres of
mass and inertias off, identification_data.py's seed 1), along its excitation and the
production trajectories, with MuJoCo's own accelerations (no filter, no noise), and the
half-step jump of the base wrench that separates the two readings.

    python sensor_timing.py [--seconds 4] [--check]

--check fails unless, on every trajectory, the second difference matches the mean of the two
accelerations to 1e-4 rad/s^2 RMS on every joint, and half the wrench's jump at the torque
update exceeds the sensor's noise (5 N, 5 N*m RMS) on some axis: the case study's bound for
identification from positions alone rests on both. It covers the first seconds of each
trajectory's first cycle, not the held-out second cycle, and not the derivative filter's
share of that bound.
"""

import argparse
import pathlib
import sys

import mujoco
import numpy as np

import collision_data as cd
import identification_data as idd
import robot_file

ROOT = pathlib.Path(__file__).resolve().parent.parent
SETTLE_STEPS = 1000
SENSOR_NOISE = 5.0  # N and N*m per sample, the case study's measurement model


def measure(robot, simulated, trajectory, steps):
    """Per logged instant: q, the acceleration just before and just after the torque update,
    and the base wrench under both."""
    sim = cd.Simulation(robot, trajectory, simulated)
    m, d = sim.sim.model, sim.sim.data
    q, before, after, jump = [], [], [], []
    for _ in range(steps):
        tau, _, _ = sim.control()
        d.qfrc_applied[:] = tau
        mujoco.mj_step(m, d)
        mujoco.mj_forward(m, d)  # the new instant, the torque of the step just taken
        before.append(d.qacc.copy())
        wrench_before = d.sensordata[:6].copy()
        tau, _, _ = sim.control()
        d.qfrc_applied[:] = tau
        mujoco.mj_forward(m, d)  # the new instant, the torque from there on (what is logged)
        after.append(d.qacc.copy())
        jump.append(0.5 * (d.sensordata[:6] - wrench_before))
        q.append(d.qpos.copy())
    return np.array(q), np.array(before), np.array(after), np.array(jump)


def rms(x):
    return np.sqrt((x**2).mean(axis=0))


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seconds", type=float, default=4.0)
    parser.add_argument("--check", action="store_true")
    args = parser.parse_args()
    robot = robot_file.load(ROOT / "robots" / "kuka_kr1000.yaml")
    simulated = idd.perturbed(robot, np.random.default_rng(5001))
    trajectories = [("excitation", idd.excitation_trajectory(idd.EXCITATION))]
    trajectories += [(name, trajectory) for name, (trajectory, _) in cd.TRAJECTORIES.items()]
    steps = SETTLE_STEPS + int(round(args.seconds / cd.DT))
    failures = []
    np.set_printoptions(precision=2, linewidth=150)
    for name, trajectory in trajectories:
        q, before, after, jump = measure(robot, simulated, trajectory, steps)
        second = (q[2:] - 2 * q[1:-1] + q[:-2]) / cd.DT**2
        keep = slice(SETTLE_STEPS, None)
        to_mean = rms((second - 0.5 * (before[1:-1] + after[1:-1]))[keep])
        to_after = rms((second - after[1:-1])[keep])
        print(f"{name}: second difference of q, RMS per joint [rad/s^2]")
        print(f"  minus the mean of the accelerations before and after: {np.array2string(to_mean, precision=1, formatter={'float': lambda v: f'{v:.1e}'})}")
        print(f"  minus the one after, under which the wrench is logged: {np.array2string(to_after, formatter={'float': lambda v: f'{v:.1e}'})}")
        print(f"  half-step jump of the base wrench, RMS {rms(jump[SETTLE_STEPS:])}, max {np.abs(jump[SETTLE_STEPS:]).max(axis=0)} (N, N*m)")
        if to_mean.max() > 1e-4:
            failures.append(f"{name}: the second difference misses the mean by {to_mean.max():.2e}")
        if rms(jump[SETTLE_STEPS:]).max() < SENSOR_NOISE:
            failures.append(f"{name}: half the wrench's jump is at most {rms(jump[SETTLE_STEPS:]).max():.2f} RMS, below the noise")
    if args.check and failures:
        print("\n".join(failures), file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
