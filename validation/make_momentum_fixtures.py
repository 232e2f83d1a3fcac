"""The robot's momentum by Pinocchio and by MuJoCo, for `base_momentum`: at random joint
states (q, qd), each row with its own random payload fixed to the last link drawn as
make_fixtures.py --payload draws them (a few rows carry nothing), the linear momentum and the
angular momentum about the origin of {S}, both in {S}, of the bare robot (pin_, mj_) and of
the robot carrying the row's payload (pinp_, mjp_). Columns px, py, pz (N*s), lx, ly, lz
(N*m*s).

Pinocchio: `computeCentroidalMomentum` (hg: the momentum about the centre of mass, axes of
its world, which is the robot's {0}), moved to the origin of {S}: L_S = L_G + (c - o) x P.
MuJoCo: `mj_subtreeVel` of the base body (subtree_linvel times subtree_mass, subtree_angmom
about subtree_com), moved likewise. The fixed base adds mass but no momentum.

Checks before writing: the engines agree; an empty payload changes nothing; and, tying the
momentum's sign and frames to the base wrench the other fixtures hold, along
q(t) = q + qd t + a t^2 / 2 through each state (a random acceleration `a`), Pinocchio's
(base wrench - gravity wrench) is minus the central difference of its momentum.

Writes validation/fixtures/momentum/<stem>.csv.

    python make_momentum_fixtures.py [--out DIR] [--states N] [robot.yaml ...]
"""

import argparse
import csv
import pathlib
import sys

import mujoco
import numpy as np
import pinocchio as pin

import robot_file
from engines import MujocoRobot, PinocchioRobot
from make_fixtures import ENGINES_AGREE, PAYLOAD_COLUMNS, check, payload_values, payloads, states

ROOT = pathlib.Path(__file__).resolve().parent.parent
COMPONENTS = ("px", "py", "pz", "lx", "ly", "lz")
# The central difference's error (h^2 / 6 of the third derivative) and its rounding, against
# the scale of the wrench: about 1e-8 at h = 1e-4.
DERIVATIVE_AGREES = 1e-6
STEP = 1e-4


def to_sensor(robot, linear, angular, about):
    """Momentum with its angular part about the point `about` of {0}, in {0} -> about the
    origin of {S}, in {S}."""
    rt = robot.sensor_rotation.T
    return np.concatenate([rt @ linear, rt @ (angular + np.cross(about - robot.sensor_origin, linear))])


def pinocchio_momentum(engine, q, qd):
    hg = pin.computeCentroidalMomentum(engine.model, engine.data, q, qd)
    return to_sensor(engine.robot, hg.linear.copy(), hg.angular.copy(), engine.data.com[0].copy())


def mujoco_momentum(engine, q, qd):
    model, d = engine.model, engine.data
    d.qpos[:] = q
    d.qvel[:] = qd
    d.qfrc_applied[:] = 0
    d.xfrc_applied[:] = 0
    mujoco.mj_forward(model, d)
    mujoco.mj_subtreeVel(model, d)
    base = model.body("base").id
    linear = d.subtree_linvel[base] * model.body_subtreemass[base]
    return to_sensor(engine.robot, linear, d.subtree_angmom[base].copy(), d.subtree_com[base].copy())


def fixture(path, count):
    robot = robot_file.load(path)
    n = robot.dof
    bare = {"pin": PinocchioRobot(robot), "mj": MujocoRobot(robot)}
    qs, qds, accelerations = states(robot, count, seed=20280301 + n)
    loads = payloads(path.stem, robot, count, seed=20280302 + n)
    header = [f"{k}{i + 1}" for k in ("q", "qd") for i in range(n)] + PAYLOAD_COLUMNS
    for engine in ("pin", "pinp", "mj", "mjp"):
        header += [f"{engine}_{k}" for k in COMPONENTS]
    rows = []
    worst = {"engines": 0.0, "derivative": 0.0}
    zeros = np.zeros(n)
    for q, qd, a, load in zip(qs, qds, accelerations, loads):
        carrying = {"pinp": PinocchioRobot(robot, payload=load), "mjp": MujocoRobot(robot, payload=load)}
        results = {
            "pin": pinocchio_momentum(bare["pin"], q, qd),
            "pinp": pinocchio_momentum(carrying["pinp"], q, qd),
            "mj": mujoco_momentum(bare["mj"], q, qd),
            "mjp": mujoco_momentum(carrying["mjp"], q, qd),
        }
        rows.append([repr(float(x)) for x in np.concatenate([q, qd, payload_values(load)])]
                    + [f"{x:.17g}" for engine in ("pin", "pinp", "mj", "mjp") for x in results[engine]])
        what = f"row {len(rows)}"
        for p, m in (("pin", "mj"), ("pinp", "mjp")):
            worst["engines"] = max(worst["engines"], check(robot.name, f"{what}: Pinocchio's and MuJoCo's momentum ({p}_, {m}_)",
                                                           results[p], results[m], ENGINES_AGREE))
        if load.mass == 0:
            check(robot.name, f"{what}: no payload and an empty one", results["pin"], results["pinp"], ENGINES_AGREE)
        for label, engine in (("bare", bare["pin"]), ("carrying", carrying["pinp"])):
            f, m, _ = engine.dynamics(q, qd, a)
            gf, gm, _ = engine.dynamics(q, zeros, zeros)
            at = lambda t: pinocchio_momentum(engine, q + qd * t + a * t * t / 2, qd + a * t)  # noqa: E731
            rate = (at(STEP) - at(-STEP)) / (2 * STEP)
            dynamic = np.concatenate([f - gf, m - gm])
            worst["derivative"] = max(worst["derivative"], check(
                robot.name, f"{what} ({label}): base wrench - gravity wrench and -d/dt momentum", dynamic, -rate, DERIVATIVE_AGREES))
    return robot, header, rows, worst


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=pathlib.Path, default=ROOT / "validation" / "fixtures" / "momentum")
    parser.add_argument("--states", type=int, default=200)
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
        where = target.relative_to(ROOT) if target.is_relative_to(ROOT) else target
        print(f"{path.name}: {len(rows)} states -> {where}; Pinocchio vs MuJoCo {worst['engines']:.1e} of scale, "
              f"base wrench - gravity wrench against -d/dt momentum {worst['derivative']:.1e}")
    if not robots:
        sys.exit("no robot files")


if __name__ == "__main__":
    main()
