"""Drive torques (format 1.2) by Pinocchio and MuJoCo: for each robot file with drives, random
states with Pinocchio's `rnea` under `model.armature` (which adds armature * qdd itself, since
Pinocchio 3) plus the friction law, and Pinocchio's forward dynamics with the armature (`aba`
under the drive torques less friction), which must give the state's qdd back. Checks on the
way: `rnea` with the armature less `rnea` without it is armature * qdd.

MuJoCo on its own terms: the joint's `armature` (added to the mass matrix's diagonal) and
`damping` (the viscous term, a passive force MuJoCo's inverse dynamics counts), with the rest of
the law (Coulomb's tanh and the offset, which `frictionloss`, a constraint, is not) added in
Python; `mj_inverse` for the torques, `mj_forward` under them for the accelerations.

Writes validation/fixtures/drives/<stem>.csv: q, qd, qdd, then `tau` (Pinocchio's drive
torques), `aba` (Pinocchio's accelerations from tau), `mj_tau` and `mj_aba` (MuJoCo's).

    python make_drive_fixtures.py [--out DIR] [--states N] robot.yaml ...
"""

import argparse
import pathlib
import sys

import numpy as np
import pinocchio as pin

import robot_file
from engines import MujocoRobot, PinocchioRobot

# Pinocchio's aba with armature against the state's qdd, relative to its scale.
ABA_AGREES = 1e-9


def fixture(path, count):
    robot = robot_file.load(path)
    pin_robot = PinocchioRobot(robot)
    model, data = pin_robot.model, pin_robot.data
    n = robot.dof
    armature = np.array([j.drive[0] for j in robot.joints])
    bare = model.copy()
    bare_data = bare.createData()
    model.armature = armature
    mj = MujocoRobot(robot)
    mj.model.dof_armature[:] = armature
    mj.model.dof_damping[:] = [j.drive[1] for j in robot.joints]
    rng = np.random.default_rng(20271222 + n)
    rows = []
    worst = 0.0
    for k in range(count):
        q = rng.uniform(-3.0, 3.0, n)
        # A third of the states inside the Coulomb turn, where tanh is steepest.
        speed = 0.03 if k % 3 == 0 else 3.0
        qd = rng.uniform(-speed, speed, n)
        qdd = rng.uniform(-6.0, 6.0, n)
        with_rotors = pin.rnea(model, data, q, qd, qdd).copy()
        links = pin.rnea(bare, bare_data, q, qd, qdd).copy()
        rotors = float(np.max(np.abs(with_rotors - links - armature * qdd))) / max(1.0, float(np.max(np.abs(links))))
        if rotors > ABA_AGREES:
            sys.exit(f"{robot.name}: rnea with the armature is not rnea + armature * qdd ({rotors:.3e})")
        friction = np.array([robot_file.friction_torque(j.drive, v) for j, v in zip(robot.joints, qd)])
        tau = with_rotors + friction
        qdd_back = pin.aba(model, data, q, qd, tau - friction).copy()
        err = float(np.max(np.abs(qdd_back - qdd))) / max(1.0, float(np.max(np.abs(qdd))))
        if err > ABA_AGREES:
            sys.exit(f"{robot.name}: Pinocchio's aba with armature misses qdd by {err:.3e}")
        worst = max(worst, err)
        # MuJoCo: armature and damping its own, the rest of the law added.
        rest = friction - np.array([j.drive[1] for j in robot.joints]) * qd
        _, _, mj_links = mj.dynamics(q, qd, qdd)
        mj_tau = mj_links + rest
        mj_qdd = mj.forward(q, qd, tau - rest)
        for what, ours, theirs in (("torques", mj_tau, tau), ("accelerations", mj_qdd, qdd)):
            gap = float(np.max(np.abs(ours - theirs))) / max(1.0, float(np.max(np.abs(theirs))))
            if gap > ABA_AGREES:
                sys.exit(f"{robot.name}: MuJoCo's drive {what} differ from Pinocchio's by {gap:.3e}")
        rows.append([repr(float(x)) for x in np.concatenate([q, qd, qdd])] +
                    [f"{x:.17g}" for x in np.concatenate([tau, qdd_back, mj_tau, mj_qdd])])
    header = [f"{k}{i + 1}" for k in ("q", "qd", "qdd", "tau", "aba", "mj_tau", "mj_aba") for i in range(n)]
    return robot, header, rows, worst


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path(__file__).parent / "fixtures" / "drives")
    parser.add_argument("--states", type=int, default=200)
    parser.add_argument("robots", nargs="+", type=pathlib.Path)
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    for path in args.robots:
        robot, header, rows, worst = fixture(path, args.states)
        with open(args.out / f"{path.stem}.csv", "w") as f:
            f.write(",".join(header) + "\n")
            for row in rows:
                f.write(",".join(row) + "\n")
        print(f"{robot.name}: {len(rows)} states; aba with armature gives qdd back to {worst:.2e}")


if __name__ == "__main__":
    main()
