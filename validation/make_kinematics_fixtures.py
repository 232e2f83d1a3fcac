"""Forward kinematics, Jacobians and the acceleration bias by Pinocchio and by MuJoCo, for
`forward_kinematics`, `flange_pose`, `flange_jacobian`, `jacobian_at` and
`flange_jacobian_dot_qd`: at random joint states (q, qd), everything in the sensor frame {S}.

Robot files (the bundled robots, the random chains, the robots with a tool): each engine is
built from the file (engines.py: the D-H frames read independently of the Rust front end), with
an operational frame at every D-H link frame {i}, one at the flange ({N} composed with the
file's `tool`) and one at a point fixed to a middle link. URDFs: Pinocchio's and MuJoCo's own
parsers (make_urdf_fixtures.py), the flange being the tip link's frame and {S} the root link's.

Columns: q1..qN, qd1..qdN, then per engine (pin_, mj_):
- `f<i>_r<row><col>` and `f<i>_o<x|y|z>`: frame {i}'s rotation and origin (robot files only);
- `flange_r<row><col>`, `flange_o<x|y|z>`: the flange;
- `J<row>_<col>`: the flange's Jacobian, rows vx vy vz wx wy wz, columns the joints;
- `P<row>_<col>`: the Jacobian of the point `point_x, point_y, point_z` (m, in the frame of the
  link `point_link`, counted from 0 for frame {1}; robot files only);
- `a1..a6`: dJ/dt qd, the flange's classical acceleration (linear, then angular) at qdd = 0.

Pinocchio: `framesForwardKinematics`, `computeJointJacobians` and `getFrameJacobian`
(LOCAL_WORLD_ALIGNED: linear velocity of the frame's origin and angular velocity, world axes),
`forwardKinematics(q, qd, 0)` and `getFrameClassicalAcceleration` (LOCAL_WORLD_ALIGNED: the
origin's classical acceleration, not the spatial one), all moved from the world ({0}, or the
URDF's root) to {S}. MuJoCo: `xpos`/`xmat` after `mj_kinematics`, `mj_jac` at the frame's
origin, `mj_jacDot` times qd.

Checks before writing: the engines agree; each Jacobian times qd equals the central difference
of its frame's origin and orientation along q + qd t; the central difference of the Jacobian
along q + qd t, times qd, equals dJ/dt qd.

Writes validation/fixtures/kinematics/<stem>.csv (and urdf/<stem>.csv with --urdf).

    python make_kinematics_fixtures.py [--out DIR] [--states N] [--urdf] [robot.yaml ...]
"""

import argparse
import csv
import json
import pathlib
import sys

import mujoco
import numpy as np
import pinocchio as pin

import robot_file
from engines import MujocoRobot, PinocchioRobot
from make_fixtures import ENGINES_AGREE, check, states
from robot_file import joint_frames

ROOT = pathlib.Path(__file__).resolve().parent.parent
STEP = 1e-5
# The central differences' error (h^2 / 6 of the third derivative) and rounding (1e-16 / h),
# against each quantity's scale.
DERIVATIVE_AGREES = 1e-7
# Where the point of `jacobian_at` sits on its link, m in that link's frame.
POINT = np.array([0.1, -0.05, 0.2])
LINEAR_ANGULAR = ("vx", "vy", "vz", "wx", "wy", "wz")
# The URDF chains of validation/fixtures/urdf/index.json given here (tip links with a fixed
# offset from the last joint, a locked gripper, continuous and prismatic joints, skew axes).
URDFS = ("ur5_robot", "panda", "kinova", "double_pendulum_continuous", "skew_chain", "gantry_wrist")


def pose_names(label):
    return [f"{label}_r{r + 1}{c + 1}" for r in range(3) for c in range(3)] + [f"{label}_o{x}" for x in "xyz"]


def pose_values(r, p):
    return list(np.asarray(r).reshape(9)) + list(p)


def matrix_names(label, n):
    return [f"{label}{r + 1}_{c + 1}" for r in range(6) for c in range(n)]


class Sensor:
    """The change from {0} (the engines' world) to {S}."""

    def __init__(self, origin, rotation):
        self.origin, self.rt = np.asarray(origin), np.asarray(rotation).T

    def pose(self, r, p):
        return self.rt @ r, self.rt @ (p - self.origin)

    def rows(self, six_by_n):
        """A 6 x n (or 6) array of linear and angular rows, world axes -> axes of {S}."""
        m = np.asarray(six_by_n)
        return np.concatenate([self.rt @ m[:3], self.rt @ m[3:]])


def pinocchio_kinematics(model, data, frames, q, qd, sensor):
    """{frame name: (R, p)} in {S}, and the Jacobians and the bias of `jacobians`' frames."""
    n = model.nv
    pin.framesForwardKinematics(model, data, q)
    poses = {name: sensor.pose(data.oMf[fid].rotation, data.oMf[fid].translation) for name, fid in frames.items()}
    pin.computeJointJacobians(model, data, q)
    # A 6 x 1 Jacobian comes back from eigenpy as a vector: reshaped.
    jacobians = {name: sensor.rows(pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED).reshape(6, n))
                 for name, fid in frames.items()}
    pin.forwardKinematics(model, data, q, qd, np.zeros(n))
    a = pin.getFrameClassicalAcceleration(model, data, frames["flange"], pin.LOCAL_WORLD_ALIGNED)
    bias = sensor.rows(np.concatenate([a.linear, a.angular]))
    return poses, jacobians, bias


def mujoco_kinematics(model, data, frames, q, qd, sensor):
    """The same from MuJoCo: `frames` maps a name to (body id, R, p of the frame in the body)."""
    n = model.nv
    data.qpos[:] = q
    data.qvel[:] = qd
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    poses, jacobians, bias = {}, {}, None
    for name, (body, r, p) in frames.items():
        rb, pb = data.xmat[body].reshape(3, 3), data.xpos[body]
        origin = pb + rb @ p
        poses[name] = sensor.pose(rb @ r, origin)
        jacp, jacr = np.zeros((3, n)), np.zeros((3, n))
        mujoco.mj_jac(model, data, jacp, jacr, origin, body)
        jacobians[name] = sensor.rows(np.vstack([jacp, jacr]))
        if name == "flange":
            mujoco.mj_comVel(model, data)
            dp, dr = np.zeros((3, n)), np.zeros((3, n))
            mujoco.mj_jacDot(model, data, dp, dr, origin, body)
            bias = sensor.rows(np.concatenate([dp @ qd, dr @ qd]))
    return poses, jacobians, bias


def differences(name, evaluate, q, qd, poses, jacobians, bias):
    """J qd against d/dt of each frame's pose, and d/dt J qd against the bias, along q + qd t.
    `evaluate(q)` gives (poses, jacobians) at q."""
    worst = 0.0
    (before, j_before), (after, j_after) = evaluate(q - qd * STEP), evaluate(q + qd * STEP)
    for frame, (r, _) in poses.items():
        v = (after[frame][1] - before[frame][1]) / (2 * STEP)
        # dR/dt = skew(w) R: w from the antisymmetric part of dR/dt R^T.
        w_skew = (after[frame][0] - before[frame][0]) / (2 * STEP) @ r.T
        w = np.array([w_skew[2, 1] - w_skew[1, 2], w_skew[0, 2] - w_skew[2, 0], w_skew[1, 0] - w_skew[0, 1]]) / 2
        worst = max(worst, check(name, f"{frame}: J qd and the pose's rate", jacobians[frame] @ qd,
                                 np.concatenate([v, w]), DERIVATIVE_AGREES))
    rate = (j_after["flange"] - j_before["flange"]) / (2 * STEP) @ qd
    return max(worst, check(name, "dJ/dt qd and the Jacobian's rate", bias, rate, DERIVATIVE_AGREES))


def robot_fixture(path, count):
    robot = robot_file.load(path)
    n = robot.dof
    sensor = Sensor(robot.sensor_origin, robot.sensor_rotation)
    point_link = n // 2
    links = [link_pose for _, link_pose in joint_frames(robot)]
    r_n, p_n = links[-1]
    # Each D-H frame, the flange and the point, in their joints' frames.
    placements = {f"f{i + 1}": (i, r, p) for i, (r, p) in enumerate(links)}
    placements["flange"] = (n - 1, r_n @ robot.tool_rotation, p_n + r_n @ robot.tool_origin)
    r_k, p_k = links[point_link]
    placements["point"] = (point_link, r_k, p_k + r_k @ POINT)

    pinocchio = PinocchioRobot(robot)
    model = pinocchio.model
    frames = {}
    for name, (i, r, p) in placements.items():
        joint = i + 1
        frames[name] = model.addFrame(pin.Frame(name, joint, model.joints[joint].id, pin.SE3(r, p), pin.FrameType.OP_FRAME))
    data = model.createData()
    mj = MujocoRobot(robot)
    bodies = {name: (mujoco.mj_name2id(mj.model, mujoco.mjtObj.mjOBJ_BODY, robot.joints[i].name), r, p)
              for name, (i, r, p) in placements.items()}

    header = [f"{k}{i + 1}" for k in ("q", "qd") for i in range(n)] + ["point_link", "point_x", "point_y", "point_z"]
    for engine in ("pin", "mj"):
        for i in range(n):
            header += pose_names(f"{engine}_f{i + 1}")
        header += pose_names(f"{engine}_flange") + matrix_names(f"{engine}_J", n) + matrix_names(f"{engine}_P", n)
        header += [f"{engine}_a{k + 1}" for k in range(6)]
    qs, qds, _ = states(robot, count, seed=20280401 + n)
    rows, worst = [], {"engines": 0.0, "derivative": 0.0}
    for q, qd in zip(qs, qds):
        results = {"pin": pinocchio_kinematics(model, data, frames, q, qd, sensor),
                   "mj": mujoco_kinematics(mj.model, mj.data, bodies, q, qd, sensor)}
        what = f"row {len(rows) + 1}"
        values = {}
        for engine, (poses, jacobians, bias) in results.items():
            values[engine] = [x for i in range(n) for x in pose_values(*poses[f"f{i + 1}"])]
            values[engine] += pose_values(*poses["flange"]) + list(jacobians["flange"].reshape(-1))
            values[engine] += list(jacobians["point"].reshape(-1)) + list(bias)
        worst["engines"] = max(worst["engines"], check(robot.name, f"{what}: Pinocchio's and MuJoCo's kinematics",
                                                       values["pin"], values["mj"], ENGINES_AGREE))
        evaluate = lambda at: pinocchio_kinematics(model, data, frames, at, qd, sensor)[:2]  # noqa: E731
        worst["derivative"] = max(worst["derivative"], differences(robot.name, evaluate, q, qd, *results["pin"]))
        rows.append([repr(float(x)) for x in np.concatenate([q, qd, [point_link], POINT])]
                    + [f"{x:.17g}" for engine in ("pin", "mj") for x in values[engine]])
    return header, rows, worst


def urdf_fixture(stem, entry, count):
    from make_urdf_fixtures import MujocoUrdf, PinocchioUrdf, Urdf

    path = ROOT / entry["urdf"]
    urdf = Urdf(path.read_text(), entry["tip"], entry["locked"])
    n = len(urdf.moving)
    sensor = Sensor(np.zeros(3), np.eye(3))  # {S} is the root link's frame
    pinocchio = PinocchioUrdf(path, urdf)
    model, data = pinocchio.model, pinocchio.data
    frames = {"flange": model.getFrameId(entry["tip"])}
    engines = {"pin": lambda q, qd: pinocchio_kinematics(model, data, frames, pinocchio.q(q), qd, sensor)}
    if "mj" in entry["engines"]:
        mj = MujocoUrdf(urdf)
        tip = mujoco.mj_name2id(mj.model, mujoco.mjtObj.mjOBJ_BODY, entry["tip"])
        assert tip >= 0, f"{stem}: MuJoCo has no body {entry['tip']}"
        bodies = {"flange": (tip, np.eye(3), np.zeros(3))}
        engines["mj"] = lambda q, qd: mujoco_kinematics(mj.model, mj.data, bodies, q, qd, sensor)
    header = [f"{k}{i + 1}" for k in ("q", "qd") for i in range(n)]
    for engine in engines:
        header += pose_names(f"{engine}_flange") + matrix_names(f"{engine}_J", n) + [f"{engine}_a{k + 1}" for k in range(6)]
    rng_states = np.random.default_rng(20280411 + n)
    prismatic = np.array([j.get("type") == "prismatic" for j in urdf.moving])
    qs = np.where(prismatic, rng_states.uniform(-0.5, 0.5, (count, n)), rng_states.uniform(-np.pi, np.pi, (count, n)))
    qds = rng_states.uniform(-2.0, 2.0, (count, n))
    rows, worst = [], {"engines": 0.0, "derivative": 0.0}
    for q, qd in zip(qs, qds):
        values = {}
        for engine, run in engines.items():
            poses, jacobians, bias = run(q, qd)
            values[engine] = pose_values(*poses["flange"]) + list(jacobians["flange"].reshape(-1)) + list(bias)
        if "mj" in values:
            worst["engines"] = max(worst["engines"], check(stem, f"row {len(rows) + 1}: Pinocchio's and MuJoCo's kinematics",
                                                           values["pin"], values["mj"], ENGINES_AGREE))
        evaluate = lambda at: engines["pin"](at, qd)[:2]  # noqa: E731
        worst["derivative"] = max(worst["derivative"], differences(stem, evaluate, q, qd, *engines["pin"](q, qd)))
        rows.append([repr(float(x)) for x in np.concatenate([q, qd])]
                    + [f"{x:.17g}" for engine in engines for x in values[engine]])
    return header, rows, worst


def write(target, header, rows):
    target.parent.mkdir(parents=True, exist_ok=True)
    with open(target, "w", newline="") as f:
        out = csv.writer(f, lineterminator="\n")
        out.writerow(header)
        out.writerows(rows)
    return target.relative_to(ROOT) if target.is_relative_to(ROOT) else target


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=pathlib.Path, default=ROOT / "validation" / "fixtures" / "kinematics")
    parser.add_argument("--states", type=int, default=40)
    parser.add_argument("--urdf", action="store_true", help="the URDF chains instead of robot files")
    parser.add_argument("robots", nargs="*", type=pathlib.Path)
    args = parser.parse_args()
    if args.urdf:
        index = json.loads((ROOT / "validation" / "fixtures" / "urdf" / "index.json").read_text())
        for stem in URDFS:
            header, rows, worst = urdf_fixture(stem, index[stem], args.states)
            where = write(args.out / f"{stem}.csv", header, rows)
            print(f"{stem}: {len(rows)} states -> {where}; Pinocchio vs MuJoCo {worst['engines']:.1e} of scale, "
                  f"against central differences {worst['derivative']:.1e}")
        return
    robots = args.robots or sorted((ROOT / "robots").glob("*.yaml"))
    if not robots:
        sys.exit("no robot files")
    for path in robots:
        header, rows, worst = robot_fixture(path, args.states)
        where = write(args.out / f"{path.stem}.csv", header, rows)
        print(f"{path.name}: {len(rows)} states -> {where}; Pinocchio vs MuJoCo {worst['engines']:.1e} of scale, "
              f"against central differences {worst['derivative']:.1e}")


if __name__ == "__main__":
    main()
