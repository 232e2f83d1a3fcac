"""Writes reference data for every robot file: base wrench, gravity wrench and joint torques by
Pinocchio and by MuJoCo at 1000 random joint states, as CSV (validation/fixtures/<stem>.csv).

With --payload: 200 random states, each with its own random payload fixed to the last link
(columns pl_m, pl_cx..pl_cz in {N}, pl_ixx..pl_iyz about its centre of mass, axes of {N}),
the engines carrying it (validation/fixtures/payload/<stem>.csv). A few rows carry nothing
(all zero) and a few a point mass.

With --joint-space: 200 random states, each with its own random payload drawn as --payload
draws them, and joint torques tau (columns tau1..tauN) for which the robot carrying the payload
accelerates by a random 10 rad/s^2 (2 m/s^2 prismatic) or less, Coriolis aside: tau = g + M a.
Pinocchio's mass matrix (full, row-major pin_M_i_j), nonlinear effects C qd + g (pin_nle),
gravity torques (pin_g) and forward dynamics under tau (pin_aba), of the bare robot; the same
with the row's payload (pinp_); and MuJoCo's (mj_, mjp_: mj_fullM, qfrc_bias, qfrc_bias at rest,
qacc) (validation/fixtures/joint_space/<stem>.csv). Checks: the engines agree, M is symmetric
positive definite and its columns are rnea(q, 0, e_i) - g, M aba + nle = tau, g = nle at qd = 0,
an empty payload changes nothing.

Before writing, the harness checks itself: at rest both engines read the total weight (the
payload's included) and sum r x m g about the sensor, the payload's centre of mass placed by a
forward kinematics of our own, and the two engines agree with each other; an empty payload
changes nothing.

    python make_fixtures.py [--payload | --joint-space] [--out DIR] [--states N] [robot.yaml ...]
"""

import argparse
import csv
import pathlib
import sys

import numpy as np
import pinocchio as pin

import robot_file
from engines import MujocoRobot, PinocchioRobot
from robot_file import Body, joint_frames, rot_z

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


PAYLOAD_COLUMNS = ["pl_m", "pl_cx", "pl_cy", "pl_cz", "pl_ixx", "pl_iyy", "pl_izz", "pl_ixy", "pl_ixz", "pl_iyz"]

# Payloads per robot file: lightest and heaviest (kg), largest distance of the centre of mass
# from the origin of {N} (m). The KUKA carries up to its rated 1000 kg, the Panda its 3 kg.
PAYLOAD_RANGES = {
    "kuka_kr1000": (100.0, 1000.0, 0.3),
    "franka_panda": (0.1, 3.0, 0.1),
    "stanford_arm": (0.1, 4.0, 0.1),
}


def payload_range(stem, robot):
    """Other files: up to a fifth of the robot's mass, 0.1 m off."""
    return PAYLOAD_RANGES.get(stem, (0.02 * robot.total_mass(), 0.2 * robot.total_mass(), 0.1))


def random_rotation(rng):
    v = rng.normal(size=4)  # a uniformly random unit quaternion
    w, x, y, z = v / np.linalg.norm(v)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def payload_values(body):
    """The ten pl_ columns of a payload."""
    i = body.inertia
    return [body.mass, *body.com, i[0, 0], i[1, 1], i[2, 2], i[0, 1], i[0, 2], i[1, 2]]


def payload_from_values(v):
    m, cx, cy, cz, xx, yy, zz, xy, xz, yz = (float(x) for x in v)
    return Body(m, np.array([cx, cy, cz]), np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]))


def payloads(stem, robot, count, seed):
    """Random solid boxes of random size, mass and orientation (so products of inertia are not
    zero), centre of mass anywhere within the robot's offset of the origin of {N}; every 40th
    row from the first nothing at all, every 40th from the 20th a point mass."""
    rng = np.random.default_rng(seed)
    lightest, heaviest, reach = payload_range(stem, robot)
    out = []
    for k in range(count):
        direction = rng.normal(size=3)
        com = direction / np.linalg.norm(direction) * reach * rng.uniform(0.0, 1.0)
        mass = rng.uniform(lightest, heaviest)
        a, b, c = rng.uniform(0.2, 1.0, 3) * 3 * reach
        rotation = random_rotation(rng)
        box = mass / 12 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b])
        inertia = rotation @ box @ rotation.T
        if k % 40 == 0:
            mass, com, inertia = 0.0, np.zeros(3), np.zeros((3, 3))
        elif k % 40 == 20:
            inertia = np.zeros((3, 3))
        # What the CSV holds is what the engines carry: rebuilt from the ten written numbers.
        body = payload_from_values(payload_values(Body(mass, com, (inertia + inertia.T) / 2)))
        moments = np.linalg.eigvalsh(body.inertia)
        assert moments[0] >= 0 and moments[2] <= moments[0] + moments[1], "payload not physically possible"
        out.append(body)
    return out


def last_link_frame(robot, q):
    """Pose (R, p) of the last link's frame {N} in {0} at q, by a forward kinematics of our own
    (not the engines')."""
    rot, pos = np.eye(3), np.zeros(3)
    for joint, qi, ((r, p), link_pose) in zip(robot.joints, q, joint_frames(robot)):
        pos = pos + rot @ p
        rot = rot @ r
        if joint.prismatic:
            pos = pos + rot @ np.array([0.0, 0.0, qi])
        else:
            rot = rot @ rot_z(qi)
    r, p = link_pose
    return rot @ r, pos + rot @ p


def payload_static_load(robot, payload, q):
    """The payload's weight and r x m g about the origin of {S}, in {S}."""
    rot, pos = last_link_frame(robot, q)
    w = payload.mass * robot.gravity
    rt = robot.sensor_rotation.T
    return rt @ w, rt @ np.cross(pos + rot @ payload.com - robot.sensor_origin, w)


def fixture(path, count, payload=False):
    robot = robot_file.load(path)
    pin_robot, mj_robot = PinocchioRobot(robot), MujocoRobot(robot)
    n = robot.dof
    zeros = np.zeros(n)
    header = [f"q{i + 1}" for i in range(n)] + [f"qd{i + 1}" for i in range(n)] + [f"qdd{i + 1}" for i in range(n)]
    if payload:
        header += PAYLOAD_COLUMNS
    for engine in ("pin", "mj"):
        header += [f"{engine}_{k}" for k in ("fx", "fy", "fz", "tx", "ty", "tz")]
        header += [f"{engine}_g{k}" for k in ("fx", "fy", "fz", "tx", "ty", "tz")]
        header += [f"{engine}_tau{i + 1}" for i in range(n)]
    rows = []
    worst = {"engines": 0.0, "statics": 0.0}
    if payload:
        qs, qds, qdds = states(robot, count, seed=20270110 + n)
        loads = payloads(path.stem, robot, count, seed=20270111 + n)
    else:
        qs, qds, qdds = states(robot, count, seed=20261214 + n)
        loads = [None] * count
    rt = robot.sensor_rotation.T
    for q, qd, qdd, load in zip(qs, qds, qdds, loads):
        row = [repr(float(x)) for x in np.concatenate([q, qd, qdd])]
        engines = (("pin", pin_robot), ("mj", mj_robot))
        if load is not None:
            row += [repr(float(x)) for x in payload_values(load)]
            engines = (("pin", PinocchioRobot(robot, payload=load)), ("mj", MujocoRobot(robot, payload=load)))
        results = {}
        for engine, model in engines:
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
        weight = rt @ (robot.total_mass() * robot.gravity)
        if load is not None:
            pf, pm = payload_static_load(robot, load, q)
            sf, sm, weight = sf + pf, sm + pm, weight + pf
        worst["statics"] = max(worst["statics"], check(robot.name, "gravity force and total weight", p[2], sf, STATICS_AGREE))
        worst["statics"] = max(worst["statics"], check(robot.name, "gravity force and (robot + payload mass) g", p[2], weight, STATICS_AGREE))
        worst["statics"] = max(worst["statics"], check(robot.name, "gravity moment and sum r x m g", p[3], sm, STATICS_AGREE))
        if load is not None and load.mass == 0:
            f, m, tau = pin_robot.dynamics(q, qd, qdd)
            gf, gm, _ = pin_robot.dynamics(q, zeros, zeros)
            for label, a, b in (("force", p[0], f), ("moment", p[1], m), ("gravity force", p[2], gf),
                                ("gravity moment", p[3], gm), ("joint torques", p[4], tau)):
                check(robot.name, f"no payload and an empty one: {label}", a, b, ENGINES_AGREE)
    return robot, header, rows, worst


JOINT_SPACE_GROUPS = ("M", "nle", "g", "aba")
RESIDUAL = 1e-10  # M aba + nle = tau, relative to the torques' scale
# The engines' accelerations differ by up to 2e-12 of their scale where M is ill-conditioned
# (the Stanford arm's reaches 7e5); M times their difference stays below 1e-12 of tau's.
ACCELERATIONS_AGREE = 1e-10
ACCELERATION = 10.0  # rad/s^2; a fifth of it in m/s^2 for prismatic joints


def joint_space_header(n):
    header = [f"{k}{i + 1}" for k in ("q", "qd", "tau") for i in range(n)] + PAYLOAD_COLUMNS
    for engine in ("pin", "pinp", "mj", "mjp"):
        header += [f"{engine}_M_{i + 1}_{j + 1}" for i in range(n) for j in range(n)]
        header += [f"{engine}_{k}{i + 1}" for k in ("nle", "g", "aba") for i in range(n)]
    return header


def joint_space_fixture(path, count):
    """Joint-space dynamics of the bare robot and of the robot carrying each row's payload."""
    robot = robot_file.load(path)
    pin_robot, mj_robot = PinocchioRobot(robot), MujocoRobot(robot)
    n = robot.dof
    zeros = np.zeros(n)
    prismatic = np.array([j.prismatic for j in robot.joints])
    qs, qds, _ = states(robot, count, seed=20270120 + n)
    loads = payloads(path.stem, robot, count, seed=20270121 + n)
    rng = np.random.default_rng(20270122 + n)
    accelerations = rng.uniform(-ACCELERATION, ACCELERATION, (count, n)) * np.where(prismatic, 0.2, 1.0)
    rows = []
    worst = {g: 0.0 for g in JOINT_SPACE_GROUPS} | {"aba as torques": 0.0, "residual": 0.0, "cond": 0.0}
    accelerations_seen = {"pin": [], "pinp": []}
    for q, qd, a, load in zip(qs, qds, accelerations, loads):
        pinp, mjp = PinocchioRobot(robot, payload=load), MujocoRobot(robot, payload=load)
        m_p, _, g_p, _ = pinp.joint_space(q, zeros, zeros)
        tau = g_p + m_p @ a  # written by repr: the CSV holds what the engines are given
        row = [repr(float(x)) for x in np.concatenate([q, qd, tau, payload_values(load)])]
        results = {}
        for engine, model in (("pin", pin_robot), ("pinp", pinp), ("mj", mj_robot), ("mjp", mjp)):
            results[engine] = model.joint_space(q, qd, tau)
            row += [f"{x:.17g}" for x in np.concatenate([results[engine][0].reshape(-1), *results[engine][1:]])]
        rows.append(row)
        for engine, model in (("pin", pin_robot), ("pinp", pinp), ("mj", mj_robot), ("mjp", mjp)):
            mass_matrix, nle, gravity, qdd = results[engine]
            what = f"{engine}_ at row {len(rows)}"
            if engine.startswith("pin"):
                # crba against rnea: column i of M is the torque of a unit acceleration of joint i.
                columns = np.column_stack([pin.rnea(model.model, model.data, q, zeros, e) - gravity for e in np.eye(n)])
                check(robot.name, f"{what}: M and rnea(q, 0, e_i) - g", mass_matrix, columns, ENGINES_AGREE)
            check(robot.name, f"{what}: M and its transpose", mass_matrix, mass_matrix.T, 0.0)
            eigenvalues = np.linalg.eigvalsh(mass_matrix)
            if eigenvalues[0] <= 0:
                sys.exit(f"{robot.name}: {what}: M not positive definite")
            worst["cond"] = max(worst["cond"], eigenvalues[-1] / eigenvalues[0])
            worst["residual"] = max(worst["residual"], check(robot.name, f"{what}: M aba + nle and tau", mass_matrix @ qdd + nle, tau, RESIDUAL))
            if engine.startswith("pin"):  # MuJoCo's g is its qfrc_bias at rest already
                rest = pin.nonLinearEffects(model.model, model.data, q, zeros)
                check(robot.name, f"{what}: g and nle at qd = 0", gravity, rest, ENGINES_AGREE)
        for pin_engine, mj_engine in (("pin", "mj"), ("pinp", "mjp")):
            for group, a_, b_ in zip(JOINT_SPACE_GROUPS, results[pin_engine], results[mj_engine]):
                worst[group] = max(worst[group], check(robot.name, f"Pinocchio and MuJoCo {group} ({pin_engine}_ and {mj_engine}_)", a_, b_,
                                                       ACCELERATIONS_AGREE if group == "aba" else ENGINES_AGREE))
            # As torques, the accelerations agree to 1e-12: the difference above is M's condition.
            mass_matrix, aba_pin, aba_mj = results[pin_engine][0], results[pin_engine][3], results[mj_engine][3]
            err = float(np.max(np.abs(mass_matrix @ (aba_pin - aba_mj)))) / scale(tau)
            if err > ENGINES_AGREE:
                sys.exit(f"{robot.name}: Pinocchio and MuJoCo M aba ({pin_engine}_ and {mj_engine}_) differ by {err:.3e} of tau's scale")
            worst["aba as torques"] = max(worst["aba as torques"], err)
        if load.mass == 0:
            for engine in ("pin", "mj"):
                for group, a_, b_ in zip(JOINT_SPACE_GROUPS, results[engine], results[engine + "p"]):
                    check(robot.name, f"no payload and an empty one: {engine}_{group}", a_, b_, ENGINES_AGREE)
        for engine in ("pin", "pinp"):
            accelerations_seen[engine].append(np.abs(results[engine][3]))
    for engine, seen in accelerations_seen.items():
        worst[f"{engine}_aba median"] = float(np.median(seen))
        worst[f"{engine}_aba max"] = float(np.max(seen))
    return robot, joint_space_header(n), rows, worst


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    mode = parser.add_mutually_exclusive_group()
    mode.add_argument("--payload", action="store_true", help="a random payload on the last link in every row")
    mode.add_argument("--joint-space", action="store_true", help="mass matrix, nonlinear effects, gravity torques, forward dynamics")
    parser.add_argument("--out", type=pathlib.Path,
                        help="default validation/fixtures (--payload: validation/fixtures/payload, --joint-space: validation/fixtures/joint_space)")
    parser.add_argument("--states", type=int, help="default 1000 (--payload, --joint-space: 200)")
    parser.add_argument("robots", nargs="*", type=pathlib.Path)
    args = parser.parse_args()
    sub = "payload" if args.payload else "joint_space" if args.joint_space else ""
    out_dir = args.out or ROOT / "validation" / "fixtures" / sub
    count = args.states or (200 if sub else 1000)
    robots = args.robots or sorted((ROOT / "robots").glob("*.yaml"))
    out_dir.mkdir(parents=True, exist_ok=True)
    for path in robots:
        if args.joint_space:
            robot, header, rows, worst = joint_space_fixture(path, count)
        else:
            robot, header, rows, worst = fixture(path, count, payload=args.payload)
        target = out_dir / f"{path.stem}.csv"
        with open(target, "w", newline="") as f:
            out = csv.writer(f, lineterminator="\n")
            out.writerow(header)
            out.writerows(rows)
        where = target.relative_to(ROOT) if target.is_relative_to(ROOT) else target
        if args.joint_space:
            print(f"{path.name}: {len(rows)} states -> {where}; Pinocchio vs MuJoCo "
                  + ", ".join(f"{g} {worst[g]:.1e}" for g in JOINT_SPACE_GROUPS)
                  + f" of scale (aba as torques {worst['aba as torques']:.1e}, cond(M) up to {worst['cond']:.1e}); "
                  + f"M aba + nle - tau {worst['residual']:.1e}; |aba| median/max "
                  + f"{worst['pin_aba median']:.2g}/{worst['pin_aba max']:.3g} bare, "
                  + f"{worst['pinp_aba median']:.2g}/{worst['pinp_aba max']:.3g} with the payload")
        else:
            print(f"{path.name}: {len(rows)} states -> {where}; "
                  f"Pinocchio vs MuJoCo {worst['engines']:.1e}, statics {worst['statics']:.1e} of scale")


if __name__ == "__main__":
    main()
