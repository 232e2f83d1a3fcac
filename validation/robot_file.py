"""Reads a robot file (format version 1.2) into plain numpy data, SI units.

Written from the format's spec (shared/spec/robot-description.md), independently of the Rust
front end: the references must not inherit our parser's mistakes. Validation is minimal here;
the files it reads have already passed the Rust compiler's checks.
"""

from dataclasses import dataclass, field
import math

import numpy as np
import yaml


@dataclass
class Body:
    mass: float
    com: np.ndarray  # in the body's frame, m
    inertia: np.ndarray  # 3x3 about the COM, axes of the body's frame, kg m^2


@dataclass
class Joint:
    name: str
    prismatic: bool
    alpha: float
    a: float
    d: float
    theta: float
    link: Body
    capsule: dict | None = None
    # Format 1.2: armature, viscous, coulomb, offset, smoothing (SI); zeros and 0.01 if absent.
    drive: tuple = (0.0, 0.0, 0.0, 0.0, 0.01)


@dataclass
class Robot:
    name: str
    convention: str  # "modified" | "standard"
    gravity: np.ndarray
    sensor_origin: np.ndarray
    sensor_rotation: np.ndarray  # {S} -> {0}
    base: Body | None
    joints: list = field(default_factory=list)
    # Format 1.2 `tool`: the flange's pose in {N}, R = Rz(yaw) Ry(pitch) Rx(roll); identity if absent.
    tool_origin: np.ndarray = field(default_factory=lambda: np.zeros(3))
    tool_rotation: np.ndarray = field(default_factory=lambda: np.eye(3))  # tool -> {N}

    @property
    def dof(self):
        return len(self.joints)

    def total_mass(self):
        return (self.base.mass if self.base else 0.0) + sum(j.link.mass for j in self.joints)


def rot_x(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def rot_y(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rot_z(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def drive_of(d):
    """(armature, viscous, coulomb, offset, smoothing) of a joint's `drive`, SI always."""
    f = d.get("friction", {})
    return (float(d.get("armature", 0.0)), float(f.get("viscous", 0.0)), float(f.get("coulomb", 0.0)),
            float(f.get("offset", 0.0)), float(f.get("smoothing", 0.01)))


def friction_torque(drive, qd):
    """tau_f = viscous qd + coulomb tanh(qd / smoothing) + offset (the format's law)."""
    _, viscous, coulomb, offset, smoothing = drive
    return viscous * qd + coulomb * math.tanh(qd / smoothing) + offset


def load(path):
    with open(path) as f:
        doc = yaml.safe_load(f)
    units = doc.get("units", {})
    length = {"m": 1.0, "mm": 1e-3}[units.get("length", "m")]
    angle = {"rad": 1.0, "deg": math.pi / 180}[units.get("angle", "rad")]
    inertia_unit = {"kg*m^2": 1.0, "kg*mm^2": 1e-6}[units.get("inertia", "kg*m^2")]

    def vec(v, scale=1.0):
        assert len(v) == 3
        return np.array([float(x) for x in v]) * scale

    def body(b):
        i = b["inertia"]
        xy, xz, yz = (float(i.get(k, 0.0)) for k in ("xy", "xz", "yz"))
        tensor = np.array(
            [[float(i["xx"]), xy, xz], [xy, float(i["yy"]), yz], [xz, yz, float(i["zz"])]]
        )
        return Body(float(b["mass"]), vec(b["com"], length), tensor * inertia_unit)

    sensor = doc.get("sensor", {})
    roll, pitch, yaw = vec(sensor.get("rpy", [0, 0, 0]), angle)
    tool = doc.get("tool", {})
    tool_rpy = vec(tool.get("rpy", [0, 0, 0]), angle)
    joints = []
    for i, j in enumerate(doc["joints"]):
        capsule = j["link"].get("capsule")
        if capsule is not None:
            capsule = {
                "from": vec(capsule["from"], length),
                "to": vec(capsule["to"], length),
                "radius": float(capsule["radius"]) * length,
            }
        joints.append(
            Joint(
                name=j.get("name", f"joint{i + 1}"),
                prismatic=j["type"] == "prismatic",
                alpha=float(j["alpha"]) * angle,
                a=float(j["a"]) * length,
                d=float(j["d"]) * length,
                theta=float(j["theta"]) * angle,
                link=body(j["link"]),
                capsule=capsule,
                drive=drive_of(j.get("drive", {})),
            )
        )
    return Robot(
        name=doc["name"],
        convention=doc["convention"],
        gravity=vec(doc.get("gravity", [0, 0, -9.80665])),
        sensor_origin=vec(sensor.get("origin", [0, 0, 0]), length),
        sensor_rotation=rot_z(yaw) @ rot_y(pitch) @ rot_x(roll),
        base=body(doc["base"]) if "base" in doc else None,
        joints=joints,
        tool_origin=vec(tool.get("origin", [0, 0, 0]), length),
        tool_rotation=rot_z(tool_rpy[2]) @ rot_y(tool_rpy[1]) @ rot_x(tool_rpy[0]),
    )


def joint_frames(robot):
    """For each joint: (R, p) of its joint frame in its parent joint frame, where the joint
    turns about (or slides along) its own z axis, with the joint variable at its offset value
    (theta for revolute, d for prismatic) folded in; and (R, p) of the link's D-H frame {i}
    in that joint frame (identity for modified D-H)."""
    out = []
    for i, j in enumerate(robot.joints):
        if robot.convention == "modified":
            # T = RotX(alpha) TransX(a) RotZ(theta) TransZ(d)
            r = rot_x(j.alpha) @ rot_z(j.theta)
            p = rot_x(j.alpha) @ (np.array([j.a, 0, 0]) + rot_z(j.theta) @ np.array([0, 0, j.d]))
            link = (np.eye(3), np.zeros(3))
        else:
            # T = RotZ(theta) TransZ(d) TransX(a) RotX(alpha); joint i turns about z_{i-1}.
            # The joint frame is {i-1} RotZ(theta) TransZ(d); {i} follows TransX(a) RotX(alpha).
            if i == 0:
                pr, pp = np.eye(3), np.zeros(3)
            else:
                prev = robot.joints[i - 1]
                pr, pp = rot_x(prev.alpha), np.array([prev.a, 0, 0])
            r = pr @ rot_z(j.theta)
            p = pp + pr @ np.array([0, 0, j.d])
            link = (rot_x(j.alpha), np.array([j.a, 0, 0]))
        out.append(((r, p), link))
    return out


def body_in_joint_frame(body, link_pose):
    """COM and inertia about the COM of a link, expressed in its joint frame."""
    r, p = link_pose
    return p + r @ body.com, r @ body.inertia @ r.T
