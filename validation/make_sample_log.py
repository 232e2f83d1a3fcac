"""The sample log a new user tries `dh identify` and `dh payload` on (examples/logs/).

A Franka Panda (robots/franka_panda.yaml) whose links are off the file (each link's mass and
inertia scaled by up to 5 %, its centre of mass moved by up to 20 mm) and whose drives the file does not know (armature and friction of a real Panda's size,
fixed below), following the excitation that `dh excite robots/franka_panda.yaml --seconds 8
--rate 1000` designs for the file (the trajectory is read from --trajectory). MuJoCo computes,
state by state, what the robot needs for it: its inverse dynamics with the joints' `armature`
and `damping` (the viscous term) plus the rest of the friction law as the joint torques, and
the force/torque sensor under the base. The log then gets what a real one has: Gaussian noise
(0.5 N and 0.05 N*m on the sensor, 0.05 N*m on the torques), a sensor offset, and positions
written with 6 significant digits; velocities and accelerations are not logged (dh estimates
them from q).

Columns: t, q1..q7, fx, fy, fz, mx, my, mz, tau1..tau7 (SI; the wrench the robot exerts on the
sensor, in {S}).

    python make_sample_log.py --trajectory traj.csv [--out examples/logs/panda_excitation.csv]
"""

import argparse
import copy
import pathlib

import numpy as np

import robot_file
from engines import MujocoRobot

ROOT = pathlib.Path(__file__).resolve().parent.parent
SEED = 20261222
# Per joint: armature (kg*m^2), viscous (N*m*s/rad), Coulomb (N*m), offset (N*m), smoothing (rad/s).
DRIVES = [
    (0.25, 0.10, 0.8, 0.02, 0.05),
    (0.25, 0.12, 1.0, -0.03, 0.05),
    (0.20, 0.08, 0.7, 0.01, 0.05),
    (0.20, 0.10, 0.9, 0.00, 0.05),
    (0.08, 0.05, 0.4, 0.02, 0.05),
    (0.08, 0.04, 0.5, -0.01, 0.05),
    (0.05, 0.03, 0.3, 0.01, 0.05),
]
SENSOR_NOISE = (0.5, 0.05)  # N, N*m per sample
TORQUE_NOISE = 0.05  # N*m per sample
OFFSET = np.array([3.0, -2.0, 5.0, 0.3, -0.2, 0.1])  # the sensor's, N and N*m


def perturbed(robot, rng):
    """A copy with each link's mass and inertia scaled by up to 5 % (one factor, so the inertia
    stays possible) and its centre of mass moved by up to 20 mm."""
    robot = copy.deepcopy(robot)
    for joint in robot.joints:
        link = joint.link
        scale = 1.0 + rng.uniform(-0.05, 0.05)
        link.mass *= scale
        link.inertia = link.inertia * scale
        offset = rng.normal(size=3)
        link.com = link.com + offset / np.linalg.norm(offset) * rng.uniform(0.0, 0.020)
    return robot


def significant(x, digits):
    return float(f"{x:.{digits - 1}e}")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--trajectory", type=pathlib.Path, required=True)
    parser.add_argument("--out", type=pathlib.Path, default=ROOT / "examples" / "logs" / "panda_excitation.csv")
    args = parser.parse_args()
    rng = np.random.default_rng(SEED)
    robot = perturbed(robot_file.load(ROOT / "robots" / "franka_panda.yaml"), rng)
    n = robot.dof
    mj = MujocoRobot(robot)
    mj.model.dof_armature[:] = [d[0] for d in DRIVES]
    mj.model.dof_damping[:] = [d[1] for d in DRIVES]
    rows = np.loadtxt(args.trajectory, delimiter=",", skiprows=1)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    with open(args.out, "w") as f:
        f.write(",".join(["t"] + [f"q{i + 1}" for i in range(n)] + ["fx", "fy", "fz", "mx", "my", "mz"]
                         + [f"tau{i + 1}" for i in range(n)]) + "\n")
        for row in rows:
            t, q, qd, qdd = row[0], row[1:1 + n], row[1 + n:1 + 2 * n], row[1 + 2 * n:1 + 3 * n]
            force, moment, links = mj.dynamics(q, qd, qdd)
            # MuJoCo counts armature and damping; the rest of the law is added here.
            rest = np.array([c * np.tanh(v / s) + o for (_, _, c, o, s), v in zip(DRIVES, qd)])
            tau = links + rest + rng.normal(0.0, TORQUE_NOISE, n)
            wrench = np.concatenate([force, moment]) + OFFSET
            wrench += np.concatenate([rng.normal(0.0, SENSOR_NOISE[0], 3), rng.normal(0.0, SENSOR_NOISE[1], 3)])
            values = [f"{t:.4f}"] + [repr(significant(v, 6)) for v in q] + [f"{v:.6g}" for v in wrench] + [f"{v:.6g}" for v in tau]
            f.write(",".join(values) + "\n")
    print(f"{args.out}: {len(rows)} rows, {args.out.stat().st_size / 1e6:.1f} MB")


if __name__ == "__main__":
    main()
