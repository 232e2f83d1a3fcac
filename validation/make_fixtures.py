"""Writes reference data for every robot file: base wrench, gravity wrench and joint torques by
Pinocchio and by MuJoCo at 1000 random joint states, as CSV (validation/fixtures/<stem>.csv).

Before writing, the harness checks itself: at rest both engines read the total weight and
sum r x m g about the sensor, and the two engines agree with each other.

    python make_fixtures.py [--out DIR] [--states N] [robot.yaml ...]
"""

import argparse
import csv
import pathlib
import sys

import numpy as np

import robot_file
from engines import MujocoRobot, PinocchioRobot

ROOT = pathlib.Path(__file__).resolve().parent.parent
ENGINES_AGREE = 1e-12  # relative to the quantity's scale; they agree to about 1e-15
STATICS_AGREE = 1e-12


def scale(*arrays):
    return max(1e-9, max(float(np.max(np.abs(a))) for a in arrays))


def check(name, what, a, b, tolerance):
    s = scale(a, b)
    err = float(np.max(np.abs(np.asarray(a) - np.asarray(b)))) / s
    if err > tolerance:
        sys.exit(f"{name}: {what} differ by {err:.3e} of their scale (allowed {tolerance:.0e})")
    return err


def static_load(robot, pin_robot, q):
    """Total weight and sum r x m g about the origin of {S}, in {S}, from centres of mass."""
    com, mass = pin_robot.com_and_mass(q)
    g = robot.gravity
    force = mass * g
    moment = np.cross(com - robot.sensor_origin, mass * g)
    if robot.base is not None:
        force = force + robot.base.mass * g
        moment = moment + np.cross(robot.base.com - robot.sensor_origin, robot.base.mass * g)
    rt = robot.sensor_rotation.T
    return rt @ force, rt @ moment


def states(robot, count, seed):
    rng = np.random.default_rng(seed)
    n = robot.dof
    prismatic = np.array([j.prismatic for j in robot.joints])
    q = np.where(prismatic, rng.uniform(-0.5, 0.5, (count, n)), rng.uniform(-np.pi, np.pi, (count, n)))
    return q, rng.uniform(-2.0, 2.0, (count, n)), rng.uniform(-5.0, 5.0, (count, n))


def fixture(path, count):
    robot = robot_file.load(path)
    pin_robot, mj_robot = PinocchioRobot(robot), MujocoRobot(robot)
    n = robot.dof
    zeros = np.zeros(n)
    header = [f"q{i + 1}" for i in range(n)] + [f"qd{i + 1}" for i in range(n)] + [f"qdd{i + 1}" for i in range(n)]
    for engine in ("pin", "mj"):
        header += [f"{engine}_{k}" for k in ("fx", "fy", "fz", "tx", "ty", "tz")]
        header += [f"{engine}_g{k}" for k in ("fx", "fy", "fz", "tx", "ty", "tz")]
        header += [f"{engine}_tau{i + 1}" for i in range(n)]
    rows = []
    worst = {"engines": 0.0, "statics": 0.0}
    qs, qds, qdds = states(robot, count, seed=20261214 + n)
    for q, qd, qdd in zip(qs, qds, qdds):
        row = [repr(float(x)) for x in np.concatenate([q, qd, qdd])]
        results = {}
        for engine, model in (("pin", pin_robot), ("mj", mj_robot)):
            f, m, tau = model.dynamics(q, qd, qdd)
            gf, gm, _ = model.dynamics(q, zeros, zeros)
            results[engine] = (f, m, gf, gm, tau)
            row += [f"{x:.17g}" for x in np.concatenate([f, m, gf, gm, tau])]
        rows.append(row)
        p, j = results["pin"], results["mj"]
        for label, a, b in (("force", p[0], j[0]), ("moment", p[1], j[1]), ("gravity force", p[2], j[2]),
                            ("gravity moment", p[3], j[3]), ("joint torques", p[4], j[4])):
            worst["engines"] = max(worst["engines"], check(robot.name, f"Pinocchio and MuJoCo {label}", a, b, ENGINES_AGREE))
        sf, sm = static_load(robot, pin_robot, q)
        worst["statics"] = max(worst["statics"], check(robot.name, "gravity force and total weight", p[2], sf, STATICS_AGREE))
        worst["statics"] = max(worst["statics"], check(robot.name, "gravity moment and sum r x m g", p[3], sm, STATICS_AGREE))
    return robot, header, rows, worst


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=pathlib.Path, default=ROOT / "validation" / "fixtures")
    parser.add_argument("--states", type=int, default=1000)
    parser.add_argument("robots", nargs="*", type=pathlib.Path)
    args = parser.parse_args()
    robots = args.robots or sorted((ROOT / "robots").glob("*.yaml"))
    args.out.mkdir(parents=True, exist_ok=True)
    for path in robots:
        robot, header, rows, worst = fixture(path, args.states)
        target = args.out / f"{path.stem}.csv"
        with open(target, "w", newline="") as f:
            out = csv.writer(f, lineterminator="\n")
            out.writerow(header)
            out.writerows(rows)
        print(f"{path.name}: {len(rows)} states -> {target.relative_to(ROOT) if target.is_relative_to(ROOT) else target}; "
              f"Pinocchio vs MuJoCo {worst['engines']:.1e}, statics {worst['statics']:.1e} of scale")


if __name__ == "__main__":
    main()
