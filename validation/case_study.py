"""The article's experiment on robots/kuka_kr1000.yaml, with MuJoCo in the role of ADAMS.

Trajectory (10 s, no load): joints 1-3 move, joints 4-6 stay at 0. For joint i,
    q_i(t) = c_i + A_i * sin^2(pi t / T) * sin(2 pi f_i t),   T = 10 s,
with (c, A, f) = (0, 60 deg, 0.2 Hz), (-20 deg, 25 deg, 0.3 Hz), (30 deg, 30 deg, 0.4 Hz).
The sin^2 envelope makes position, velocity and acceleration start and end at rest values
(f_i T is a whole number, so sin(2 pi f_i T) = 0 too).

Simulation: MuJoCo forward dynamics of the model engines.mjcf builds (the base welded to the
world, force/torque sensor site at {S}, no damping, armature, friction, contacts or limits),
RK4 integrator, internal step 1 ms. Control, each step: computed-torque feed-forward
(MuJoCo's inverse dynamics of the desired motion) plus PD on the tracking error, with gains
scaled by each joint's apparent inertia at the start (natural frequency 20 rad/s, damping
ratio 1), applied as joint forces.

Logged: 500 steps (every 20 ms from 20 ms to 10 s): time, the simulator's exact q, qd, qdd
and its force/torque sensor, converted to the spec's sign (what the robot exerts on the
sensor, in {S}); and the joint positions at every 1 ms step, as an encoder would give them,
for the estimated-state comparison.

    python case_study.py [--out DIR]
"""

import argparse
import csv
import math
import pathlib

import mujoco
import numpy as np

import robot_file
from engines import MujocoRobot

ROOT = pathlib.Path(__file__).resolve().parent.parent
T = 10.0
DT = 0.001
LOG_EVERY = 20  # steps: 500 logged samples over 10 s
DEG = math.pi / 180
CENTRE = np.array([0.0, -20.0, 30.0, 0.0, 0.0, 0.0]) * DEG
AMPLITUDE = np.array([60.0, 25.0, 30.0, 0.0, 0.0, 0.0]) * DEG
FREQUENCY = np.array([0.2, 0.3, 0.4, 0.0, 0.0, 0.0])
NATURAL_FREQUENCY = 20.0  # rad/s
DAMPING_RATIO = 1.0


def desired(t):
    """q, qd, qdd of the reference trajectory at time t (analytic derivatives)."""
    e = math.sin(math.pi * t / T) ** 2
    de = math.pi / T * math.sin(2 * math.pi * t / T)
    dde = 2 * (math.pi / T) ** 2 * math.cos(2 * math.pi * t / T)
    w = 2 * math.pi * FREQUENCY
    s, c = np.sin(w * t), np.cos(w * t)
    q = CENTRE + AMPLITUDE * e * s
    qd = AMPLITUDE * (de * s + e * w * c)
    qdd = AMPLITUDE * (dde * s + 2 * de * w * c - e * w * w * s)
    return q, qd, qdd


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=pathlib.Path, default=ROOT / "validation" / "case_study")
    args = parser.parse_args()
    robot = robot_file.load(ROOT / "robots" / "kuka_kr1000.yaml")
    sim = MujocoRobot(robot)
    m, d = sim.model, sim.data
    m.opt.timestep = DT
    m.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
    # A second copy of the model computes the feed-forward, so the simulated data is untouched.
    planner = MujocoRobot(robot)

    q0, _, _ = desired(0.0)
    d.qpos[:] = q0
    d.qvel[:] = 0.0
    mujoco.mj_forward(m, d)
    mass_matrix = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, mass_matrix)
    inertia = np.diag(mass_matrix).copy()
    kp = inertia * NATURAL_FREQUENCY**2
    kd = inertia * 2 * DAMPING_RATIO * NATURAL_FREQUENCY

    def control(t):
        qr, qdr, qddr = desired(t)
        _, _, feed_forward = planner.dynamics(qr, qdr, qddr)
        return feed_forward + kp * (qr - d.qpos) + kd * (qdr - d.qvel)

    logged, encoder = [], [[0.0, *d.qpos]]
    steps = int(round(T / DT))
    worst_tracking = 0.0
    for k in range(1, steps + 1):
        d.qfrc_applied[:] = control(d.time)
        mujoco.mj_step(m, d)
        encoder.append([d.time, *d.qpos])
        worst_tracking = max(worst_tracking, float(np.max(np.abs(desired(d.time)[0] - d.qpos))))
        if k % LOG_EVERY == 0:
            # The simulator's state, acceleration and sensor at this instant, all consistent.
            d.qfrc_applied[:] = control(d.time)
            mujoco.mj_forward(m, d)
            force, torque = sim.sensor_reading()
            logged.append([d.time, *d.qpos, *d.qvel, *d.qacc, *(-force), *(-torque)])

    args.out.mkdir(parents=True, exist_ok=True)
    n = robot.dof
    header = ["t"] + [f"{p}{i + 1}" for p in ("q", "qd", "qdd") for i in range(n)]
    header += ["fx", "fy", "fz", "tx", "ty", "tz"]
    with open(args.out / "kuka_simulation.csv", "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(header)
        w.writerows([[f"{x:.17g}" for x in row] for row in logged])
    with open(args.out / "kuka_encoder_1khz.csv", "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["t"] + [f"q{i + 1}" for i in range(n)])
        w.writerows([[f"{x:.17g}" for x in row] for row in encoder])
    print(f"{len(logged)} logged steps, {len(encoder)} encoder samples -> {args.out}; "
          f"largest tracking error {worst_tracking / DEG:.2e} deg")


if __name__ == "__main__":
    main()
