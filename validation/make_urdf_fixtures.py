"""Reference data for URDF robots: base wrench, gravity wrench and joint torques at
200 random joint states per file, by Pinocchio's own URDF parser and by MuJoCo's, as CSV
(validation/fixtures/urdf/<stem>.csv), and validation/fixtures/urdf/index.json describing each
chain.

The URDFs are verbatim copies from the PyPI package example-robot-data (validation/urdf/,
licences in validation/urdf/README.md); their meshes are never read. The script checks the
copies still equal the pinned package's files.

Frames and signs (docs/robot-file.md): the sensor frame {S} is the URDF's root link frame; the
base wrench is what the robot (the root link and everything fixed to it included) exerts on
the sensor, in {S}, moment about its origin. Gravity is the robot files' default,
[0, 0, -9.80665] in the root frame. Joint positions are the URDF's own: rotation about (or
travel along) the joint's `axis` as written, zero at the joint's `origin`; continuous joints as
angles (Pinocchio stores them as (cos, sin), converted here). Joints are numbered in chain
order from the root to the tip.

Columns: q1..qN, qd1..qdN, qdd1..qddN, then per engine (pin_, mj_) fx fy fz tx ty tz, the
gravity wrench gfx..gtz (qd = qdd = 0) and tau1..tauN.

Checks before writing: Pinocchio's wrench from rnea's joint forces equals the one from its
centroidal momentum rate; both engines agree to 1e-12 of scale; at rest the base force is
total mass x g and the moment sum r x m g; the masses equal the URDF's inertials summed.

    python make_urdf_fixtures.py [--out DIR] [--states N]
"""

import argparse
import csv
import json
import pathlib
import site
import sys
import xml.etree.ElementTree as ET
import zlib

import mujoco
import numpy as np
import pinocchio as pin

ROOT = pathlib.Path(__file__).resolve().parent.parent
URDF_DIR = ROOT / "validation" / "urdf"
PACKAGE = "example-robot-data"
PACKAGE_VERSION = "6.0.0"
GRAVITY = np.array([0.0, 0.0, -9.80665])
ENGINES_AGREE = 1e-12
STATICS_AGREE = 1e-12

# (file under validation/urdf, its path under the package's robots/, tip link, locked joints).
# The tip ends the chain; every link off the root-to-tip path hangs from it by fixed (or
# locked) joints. Locked joints are held at 0 and become fixed.
ROBOTS = [
    ("ur_description/ur3_robot.urdf", "ur_description/urdf/ur3_robot.urdf", "tool0", ()),
    ("ur_description/ur5_robot.urdf", "ur_description/urdf/ur5_robot.urdf", "tool0", ()),
    ("ur_description/ur10_robot.urdf", "ur_description/urdf/ur10_robot.urdf", "tool0", ()),
    ("panda_description/panda.urdf", "panda_description/urdf/panda.urdf", "panda_hand",
     ("panda_finger_joint1", "panda_finger_joint2")),
    ("kinova_description/kinova.urdf", "kinova_description/robots/kinova.urdf", "j2s6s200_end_effector", ()),
    ("xarm_description/xarm7.urdf", "xarm_description/urdf/xarm7.urdf", "link_eef", ()),
    ("z1_description/z1.urdf", "z1_description/urdf/z1.urdf", "gripperMover", ()),
    ("so_arm_description/so100.urdf", "so_arm_description/urdf/so100.urdf", "jaw", ()),
    ("so_arm_description/so101.urdf", "so_arm_description/urdf/so101.urdf", "moving_jaw_so101_v1_link", ()),
    ("double_pendulum_description/double_pendulum.urdf", "double_pendulum_description/urdf/double_pendulum.urdf", "link2", ()),
    ("double_pendulum_description/double_pendulum_continuous.urdf",
     "double_pendulum_description/urdf/double_pendulum_continuous.urdf", "link2", ()),
    ("double_pendulum_description/double_pendulum_simple.urdf",
     "double_pendulum_description/urdf/double_pendulum_simple.urdf", "link3", ()),
    ("asr_twodof_description/TwoDofs.urdf", "asr_twodof_description/urdf/TwoDofs.urdf", "Tip", ()),
    ("finger_edu_description/finger_edu.urdf", "finger_edu_description/robots/finger_edu.urdf", "finger_tip_link", ()),
    ("borinot_description/borinot_flying_arm_2.urdf", "borinot_description/urdf/borinot_flying_arm_2.urdf",
     "flying_arm_2__ee", ()),
    ("hextilt_description/hextilt_flying_arm_5.urdf", "hextilt_description/urdf/hextilt_flying_arm_5.urdf",
     "flying_arm_5__gripper", ()),
]

# Written for this project (not from the package; no copy to check): the conversion's
# corner cases that no real arm above has. (file under validation/urdf, None, tip, locked)
ROBOTS += [
    ("synthetic/skew_chain.urdf", None, "hand", ()),
    ("synthetic/gantry_wrist.urdf", None, "tool", ()),
]

MOVING = ("revolute", "continuous", "prismatic")

# Files MuJoCo cannot load as they are: Pinocchio alone (and its centroidal cross-check). The
# script asserts MuJoCo still refuses them, so a MuJoCo that learns to load them is noticed.
NO_MUJOCO = {
    "finger_edu": ("MuJoCo refuses the lower link's inertia (ixx = iyy = 0.00012, izz = 0: a rod, "
                   "physically possible) with 'inertia must have positive eigenvalues'"),
}


def package_robots_dir():
    for d in site.getsitepackages():
        p = pathlib.Path(d) / "cmeel.prefix" / "share" / "example-robot-data" / "robots"
        if p.is_dir():
            return p
    sys.exit(f"{PACKAGE} is not installed: bash validation/setup.sh")


def check_copy(path, source):
    """The committed copy equals the pinned package's file, byte for byte."""
    from importlib.metadata import version

    if version(PACKAGE) != PACKAGE_VERSION:
        sys.exit(f"{PACKAGE} {version(PACKAGE)} installed, {PACKAGE_VERSION} expected: bash validation/setup.sh")
    if path.read_bytes() != (package_robots_dir() / source).read_bytes():
        sys.exit(f"{path}: not the file {source} of {PACKAGE} {PACKAGE_VERSION}")


class Urdf:
    """The little of the URDF's tree the index and the checks need (the dynamics come from the
    engines' own parsers)."""

    def __init__(self, text, tip, locked):
        self.xml = ET.fromstring(text)
        self.name = self.xml.get("name")
        self.links = {l.get("name"): l for l in self.xml.findall("link")}
        self.joints = {j.get("name"): j for j in self.xml.findall("joint")}
        self.parent_joint = {j.find("child").get("link"): j for j in self.joints.values()}
        roots = [l for l in self.links if l not in self.parent_joint]
        assert len(roots) == 1, f"{self.name}: roots {roots}"
        self.root = roots[0]
        self.locked = set(locked)
        for name in locked:
            assert self.joints[name].get("type") in MOVING, f"{name} is not a moving joint"
        # The path root -> tip.
        path, link = [tip], tip
        while link != self.root:
            link = self.parent_joint[link].find("parent").get("link")
            path.append(link)
        self.chain = path[::-1]
        self.chain_joints = [self.parent_joint[l] for l in self.chain[1:]]
        self.moving = [j for j in self.chain_joints if self.is_moving(j)]
        # Every moving joint is on the path: the rest of the tree is rigid on it.
        off_path = [j.get("name") for j in self.joints.values() if self.is_moving(j) and j not in self.chain_joints]
        assert not off_path, f"{self.name}: moving joints off the root-to-tip path: {off_path}"

    def is_moving(self, joint):
        return joint.get("type") in MOVING and joint.get("name") not in self.locked

    def mass(self, link):
        inertial = self.links[link].find("inertial")
        return 0.0 if inertial is None else float(inertial.find("mass").get("value"))

    def total_mass(self):
        return sum(self.mass(l) for l in self.links)

    def body_of(self, link):
        """0 for the root body, i for the link moved by the i-th moving joint (and all fixed to it)."""
        while link != self.root:
            j = self.parent_joint[link]
            if self.is_moving(j):
                return 1 + self.moving.index(j)
            link = j.find("parent").get("link")
        return 0

    def bodies(self):
        out = [[] for _ in range(len(self.moving) + 1)]
        for link in self.links:
            out[self.body_of(link)].append(link)
        return out

    def for_mujoco(self):
        """The URDF text MuJoCo reads: geometry dropped (meshes are never read), locked joints
        made fixed (at 0 they leave the child at the joint's origin), limits dropped, every link its
        own body."""
        xml = ET.fromstring(ET.tostring(self.xml))
        for link in xml.findall("link"):
            for tag in ("visual", "collision"):
                for e in link.findall(tag):
                    link.remove(e)
        for joint in xml.findall("joint"):
            # Limits play no part in inverse dynamics (and MuJoCo warns on the double
            # pendulums' lower = upper = 0).
            for e in joint.findall("limit"):
                joint.remove(e)
            if joint.get("name") in self.locked:
                joint.set("type", "fixed")
                for tag in ("mimic", "axis", "dynamics"):
                    for e in joint.findall(tag):
                        joint.remove(e)
        extension = ET.SubElement(xml, "mujoco")
        ET.SubElement(extension, "compiler", fusestatic="false", discardvisual="true", balanceinertia="false",
                      inertiafromgeom="false")
        return ET.tostring(xml, encoding="unicode")


class PinocchioUrdf:
    """Pinocchio's URDF parser, fixed base; locked joints removed by buildReducedModel at 0."""

    def __init__(self, path, urdf):
        full = pin.buildModelFromUrdf(str(path))
        if urdf.locked:
            ids = [full.getJointId(n) for n in sorted(urdf.locked)]
            model = pin.buildReducedModel(full, ids, pin.neutral(full))
        else:
            model = full
        model.gravity = pin.Motion(GRAVITY, np.zeros(3))
        self.model, self.data = model, model.createData()
        names = list(model.names)[1:]
        assert names == [j.get("name") for j in urdf.moving], f"joint order {names}"
        assert all(model.parents[i] == i - 1 for i in range(1, model.njoints)), "not a chain"
        # The root frame is the universe's: Pinocchio puts the root link there.
        assert model.frames[model.getFrameId(urdf.root)].placement.isIdentity()
        self.root_body = model.inertias[0]  # the root link and all fixed to it
        self.nq2 = [model.joints[i].nq == 2 for i in range(1, model.njoints)]

    def q(self, angles):
        """Chain-order positions -> Pinocchio's configuration ((cos, sin) for continuous joints)."""
        out = []
        for a, pair in zip(angles, self.nq2):
            out += [np.cos(a), np.sin(a)] if pair else [a]
        return np.array(out)

    def root_weight(self):
        w = self.root_body.mass * GRAVITY
        return w, np.cross(self.root_body.lever, w)

    def dynamics(self, q, qd, qdd):
        m, d = self.model, self.data
        qp = self.q(q)
        tau = pin.rnea(m, d, qp, qd, qdd).copy()
        pin.forwardKinematics(m, d, qp)  # rnea leaves oMi stale
        # data.f[1]: what the root exerts on the subtree of joint 1 (gravity included), in joint
        # 1's frame. The robot exerts the opposite, plus the weight of what is fixed to the root.
        f1 = d.oMi[1].act(d.f[1])
        wf, wm = self.root_weight()
        return -f1.linear + wf, -f1.angular + wm, tau

    def dynamics_centroidal(self, q, qd, qdd):
        """The same wrench another way: total weight less the rate of the moving bodies'
        momentum, moment about the root origin."""
        m, d = self.model, self.data
        pin.computeCentroidalMomentumTimeVariation(m, d, self.q(q), qd, qdd)
        com, mass = d.com[0].copy(), d.mass[0]
        p_dot, l_dot = d.dhg.linear.copy(), d.dhg.angular.copy()
        force = mass * GRAVITY - p_dot
        wf, wm = self.root_weight()
        return force + wf, np.cross(com, force) - l_dot + wm

    def statics(self, q):
        """Total weight and sum r x m g about the root origin, from centres of mass."""
        com = pin.centerOfMass(self.model, self.data, self.q(q))
        w = self.data.mass[0] * GRAVITY
        wf, wm = self.root_weight()
        return w + wf, np.cross(com, w) + wm

    def total_mass(self):
        return sum(i.mass for i in self.model.inertias)


def quaternion(r):
    out = np.zeros(4)
    mujoco.mju_mat2Quat(out, np.ascontiguousarray(r).reshape(9))
    return out


class MujocoUrdf:
    """MuJoCo's URDF parser; the force/torque sensor site at the root link's frame, in the body
    holding the root (the root's own body, or for a root named `world` MuJoCo's world body: then
    its one child, the site at the root's pose in it). No damping, armature, friction,
    contacts, limits or springs."""

    def __init__(self, urdf):
        spec = mujoco.MjSpec.from_string(urdf.for_mujoco())
        spec.option.gravity = GRAVITY
        spec.option.disableflags |= (mujoco.mjtDisableBit.mjDSBL_CONSTRAINT | mujoco.mjtDisableBit.mjDSBL_CONTACT
                                     | mujoco.mjtDisableBit.mjDSBL_SPRING | mujoco.mjtDisableBit.mjDSBL_DAMPER)
        for j in spec.joints:
            j.damping, j.stiffness = np.zeros(3), np.zeros(3)  # polynomial coefficients in MuJoCo 4
            j.armature, j.frictionloss = 0.0, 0.0
        first = spec.compile()
        assert first.neq == 0, "equality constraints left"
        if urdf.root == "world":
            children = [b for b in range(1, first.nbody) if first.body_parentid[b] == 0]
            assert len(children) == 1, f"world has {len(children)} children"
            holder = children[0]
        else:
            holder = mujoco.mj_name2id(first, mujoco.mjtObj.mjOBJ_BODY, urdf.root)
            assert first.body_parentid[holder] == 0
        assert first.body_jntnum[holder] == 0, "the root's body moves"
        # The holder is fixed to the world at (p, R); the root frame is the world's.
        d = mujoco.MjData(first)
        mujoco.mj_kinematics(first, d)
        p, r = d.xpos[holder].copy(), d.xmat[holder].reshape(3, 3).copy()
        name = mujoco.mj_id2name(first, mujoco.mjtObj.mjOBJ_BODY, holder)
        spec.body(name).add_site(name="sensor", pos=-r.T @ p, quat=quaternion(r.T))
        spec.add_sensor(name="force", type=mujoco.mjtSensor.mjSENS_FORCE, objtype=mujoco.mjtObj.mjOBJ_SITE, objname="sensor")
        spec.add_sensor(name="torque", type=mujoco.mjtSensor.mjSENS_TORQUE, objtype=mujoco.mjtObj.mjOBJ_SITE, objname="sensor")
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        m = self.model
        names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, i) for i in range(m.njnt)]
        assert names == [j.get("name") for j in urdf.moving], f"MuJoCo joint order {names}"
        assert m.nq == m.nv == m.njnt
        assert not np.any(m.dof_damping) and not np.any(m.dof_armature)

    def total_mass(self):
        return float(np.sum(self.model.body_mass))

    def dynamics(self, q, qd, qdd):
        d = self.data
        d.qpos[:], d.qvel[:], d.qacc[:] = q, qd, qdd
        mujoco.mj_inverse(self.model, d)
        tau = d.qfrc_inverse.copy()
        mujoco.mj_rnePostConstraint(self.model, d)
        mujoco.mj_sensorAcc(self.model, d)
        # MuJoCo reports what the world exerts on the root's body: ours is the opposite.
        return -d.sensordata[0:3].copy(), -d.sensordata[3:6].copy(), tau


def scale(*arrays):
    return max(1e-9, max(float(np.max(np.abs(a))) for a in arrays))


def check(name, what, a, b, tolerance):
    err = float(np.max(np.abs(np.asarray(a) - np.asarray(b)))) / scale(a, b)
    if err > tolerance:
        sys.exit(f"{name}: {what} differ by {err:.3e} of their scale (allowed {tolerance:.0e})")
    return err


def states(urdf, count, seed):
    rng = np.random.default_rng(seed)
    n = len(urdf.moving)
    prismatic = np.array([j.get("type") == "prismatic" for j in urdf.moving])
    q = np.where(prismatic, rng.uniform(-0.5, 0.5, (count, n)), rng.uniform(-np.pi, np.pi, (count, n)))
    return q, rng.uniform(-2.0, 2.0, (count, n)), rng.uniform(-5.0, 5.0, (count, n))


def vec(text):
    return [float(x) for x in (text or "1 0 0").split()]


def fixture(file, source, tip, locked, count):
    path = URDF_DIR / file
    if source is not None:
        check_copy(path, source)
    stem = path.stem
    urdf = Urdf(path.read_text(), tip, locked)
    pin_robot = PinocchioUrdf(path, urdf)
    engines = [("pin", pin_robot)]
    if stem in NO_MUJOCO:
        try:
            MujocoUrdf(urdf)
        except ValueError:
            pass
        else:
            sys.exit(f"{stem}: MuJoCo loads it now; drop it from NO_MUJOCO")
    else:
        engines.append(("mj", MujocoUrdf(urdf)))
        check(stem, "MuJoCo's total mass and the URDF's", engines[1][1].total_mass(), urdf.total_mass(), 1e-15)
    n = len(urdf.moving)
    worst = {"engines": 0.0, "centroidal": 0.0, "statics": 0.0}
    check(stem, "Pinocchio's total mass and the URDF's", pin_robot.total_mass(), urdf.total_mass(), 1e-15)
    header = [f"{k}{i + 1}" for k in ("q", "qd", "qdd") for i in range(n)]
    for engine, _ in engines:
        header += [f"{engine}_{k}" for k in ("fx", "fy", "fz", "tx", "ty", "tz")]
        header += [f"{engine}_g{k}" for k in ("fx", "fy", "fz", "tx", "ty", "tz")]
        header += [f"{engine}_tau{i + 1}" for i in range(n)]
    zeros = np.zeros(n)
    rows = []
    weight = urdf.total_mass() * GRAVITY
    for q, qd, qdd in zip(*states(urdf, count, seed=20270301 + zlib.crc32(stem.encode()) % 1000000)):
        row = [repr(float(x)) for x in np.concatenate([q, qd, qdd])]
        results = {}
        for engine, model in engines:
            f, m, tau = model.dynamics(q, qd, qdd)
            gf, gm, _ = model.dynamics(q, zeros, zeros)
            results[engine] = (f, m, gf, gm, tau)
            row += [f"{x:.17g}" for x in np.concatenate([f, m, gf, gm, tau])]
        rows.append(row)
        p = results["pin"]
        if "mj" in results:
            j = results["mj"]
            for label, a, b in (("force", p[0], j[0]), ("moment", p[1], j[1]), ("gravity force", p[2], j[2]),
                                ("gravity moment", p[3], j[3]), ("joint torques", p[4], j[4])):
                worst["engines"] = max(worst["engines"], check(stem, f"Pinocchio and MuJoCo {label}", a, b, ENGINES_AGREE))
        cf, cm = pin_robot.dynamics_centroidal(q, qd, qdd)
        worst["centroidal"] = max(worst["centroidal"], check(stem, "rnea's and the centroidal force", p[0], cf, ENGINES_AGREE),
                                  check(stem, "rnea's and the centroidal moment", p[1], cm, ENGINES_AGREE))
        sf, sm = pin_robot.statics(q)
        worst["statics"] = max(worst["statics"], check(stem, "gravity force and total mass x g", p[2], weight, STATICS_AGREE),
                               check(stem, "gravity force and sum m g", p[2], sf, STATICS_AGREE),
                               check(stem, "gravity moment and sum r x m g", p[3], sm, STATICS_AGREE))
    bodies = urdf.bodies()
    entry = {
        "urdf": f"validation/urdf/{file}",
        "source": f"{PACKAGE} {PACKAGE_VERSION}: robots/{source}" if source else "written for dh-dynamics",
        "robot": urdf.name,
        "root": urdf.root,
        "tip": tip,
        "chain": urdf.chain,
        "locked": sorted(locked),
        "dof": n,
        "joints": [j.get("name") for j in urdf.moving],
        "joint_types": [j.get("type") for j in urdf.moving],
        "axes": [vec(j.find("axis").get("xyz") if j.find("axis") is not None else None) for j in urdf.moving],
        "fixed_on_chain": [j.get("name") for j in urdf.chain_joints if not urdf.is_moving(j)],
        "bodies": bodies,
        "body_masses": [sum(urdf.mass(l) for l in b) for b in bodies],
        "total_mass": urdf.total_mass(),
        "gravity": GRAVITY.tolist(),
        "fixture": f"validation/fixtures/urdf/{stem}.csv",
        "engines": [e for e, _ in engines],
    }
    return stem, header, rows, worst, entry


def index_text(index):
    """One robot a block, one key a line."""
    blocks = []
    for stem, entry in index.items():
        lines = [f"    {json.dumps(k)}: {json.dumps(v)}" for k, v in entry.items()]
        blocks.append(f"  {json.dumps(stem)}: {{\n" + ",\n".join(lines) + "\n  }")
    text = "{\n" + ",\n".join(blocks) + "\n}\n"
    assert json.loads(text) == index
    return text


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=pathlib.Path, default=ROOT / "validation" / "fixtures" / "urdf")
    parser.add_argument("--states", type=int, default=200)
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    index = {}
    for file, source, tip, locked in ROBOTS:
        stem, header, rows, worst, entry = fixture(file, source, tip, locked, args.states)
        target = args.out / f"{stem}.csv"
        with open(target, "w", newline="") as f:
            out = csv.writer(f, lineterminator="\n")
            out.writerow(header)
            out.writerows(rows)
        index[stem] = entry
        shown = target.relative_to(ROOT) if target.is_relative_to(ROOT) else target
        versus = f"Pinocchio vs MuJoCo {worst['engines']:.1e}" if "mj" in entry["engines"] else "Pinocchio alone"
        print(f"{file}: {entry['dof']} joints, {len(rows)} states -> {shown}; {versus}, "
              f"rnea vs centroidal {worst['centroidal']:.1e}, statics {worst['statics']:.1e} of scale")
    (args.out / "index.json").write_text(index_text(index))


if __name__ == "__main__":
    main()
