"""Base wrench and joint torques of a robot file, by Pinocchio and by MuJoCo; and the
joint-space dynamics (mass matrix, nonlinear effects, gravity torques, forward dynamics).

Sign convention of the results (the spec's): the wrench the robot exerts ON the sensor, in
the sensor frame {S}, moment about the origin of {S}.

Both engines take an optional payload: a `robot_file.Body` fixed to the last link, its centre
of mass and inertia given in the frame in which the robot file gives link N's `com` (the link's
D-H frame {N}). Each engine places it itself (Pinocchio: an inertia appended to the last joint
at the pose of {N}; MuJoCo: a jointless child body of the last link at that pose).
"""

import mujoco
import numpy as np
import pinocchio as pin

from robot_file import body_in_joint_frame, joint_frames


def to_sensor(robot, force0, moment0):
    """Force and moment about the origin of {0}, in {0} -> about and in {S}."""
    rt = robot.sensor_rotation.T
    return rt @ force0, rt @ (moment0 - np.cross(robot.sensor_origin, force0))


def base_link_weight(robot):
    """Force and moment (about the origin of {0}) of the fixed base link's weight."""
    if robot.base is None:
        return np.zeros(3), np.zeros(3)
    w = robot.base.mass * robot.gravity
    return w, np.cross(robot.base.com, w)


class PinocchioRobot:
    def __init__(self, robot, payload=None):
        self.robot = robot
        model = pin.Model()
        model.gravity = pin.Motion(robot.gravity, np.zeros(3))
        parent = 0
        for joint, ((r, p), link_pose) in zip(robot.joints, joint_frames(robot)):
            kind = pin.JointModelPZ() if joint.prismatic else pin.JointModelRZ()
            jid = model.addJoint(parent, kind, pin.SE3(r, p), joint.name)
            com, inertia = body_in_joint_frame(joint.link, link_pose)
            model.appendBodyToJoint(jid, pin.Inertia(joint.link.mass, com, inertia), pin.SE3.Identity())
            parent = jid
        if payload is not None:
            # Given in {N}; Pinocchio moves it into the last joint's frame itself.
            r, p = link_pose
            model.appendBodyToJoint(parent, pin.Inertia(payload.mass, payload.com, payload.inertia), pin.SE3(r, p))
        self.model = model
        self.data = model.createData()

    def dynamics(self, q, qd, qdd):
        """(force, moment) on the sensor in {S}, and joint torques."""
        tau = pin.rnea(self.model, self.data, q, qd, qdd).copy()
        # rnea does not refresh oMi: place joint 1's frame ourselves.
        pin.forwardKinematics(self.model, self.data, q)
        # data.f[1]: what the base exerts on link 1 (gravity included), in joint 1's frame.
        f1 = self.data.oMi[1].act(self.data.f[1])
        wf, wm = base_link_weight(self.robot)
        force, moment = to_sensor(self.robot, -f1.linear + wf, -f1.angular + wm)
        return force, moment, tau

    def com_and_mass(self, q):
        com = pin.centerOfMass(self.model, self.data, q)
        return com, self.data.mass[0]

    def joint_space(self, q, qd, tau):
        """Mass matrix (`crba`, made symmetric from its upper triangle: the C++ fills only that;
        pin 4.1's Python `crba` returns it full already, so this changes no bit), nonlinear
        effects C(q, qd) qd + g(q), gravity torques g(q), and forward dynamics (`aba`) under tau."""
        model, data = self.model, self.data
        upper = np.triu(pin.crba(model, data, q))
        mass_matrix = upper + np.triu(upper, 1).T
        nle = pin.nonLinearEffects(model, data, q, qd).copy()
        gravity = pin.computeGeneralizedGravity(model, data, q).copy()
        qdd = pin.aba(model, data, q, qd, tau).copy()
        return mass_matrix, nle, gravity, qdd


def quaternion(r):
    out = np.zeros(4)
    mujoco.mju_mat2Quat(out, np.ascontiguousarray(r).reshape(9))
    return out


def fmt(v):
    return " ".join(repr(float(x)) for x in v)


def inertial(mass, com, inertia):
    full = [inertia[0, 0], inertia[1, 1], inertia[2, 2], inertia[0, 1], inertia[0, 2], inertia[1, 2]]
    return f'<inertial pos="{fmt(com)}" mass="{mass!r}" fullinertia="{fmt(full)}"/>'


def payload_body(payload, link_pose):
    """The payload as a jointless child body of the last link, at the pose of {N} in the last
    joint's frame. MuJoCo refuses a zero `fullinertia`: a point mass (or nothing) is written
    with `diaginertia="0 0 0"`."""
    r, p = link_pose
    if np.any(payload.inertia != 0):
        inner = inertial(payload.mass, payload.com, payload.inertia)
    else:
        inner = f'<inertial pos="{fmt(payload.com)}" mass="{payload.mass!r}" diaginertia="0 0 0"/>'
    return f'<body name="payload" pos="{fmt(p)}" quat="{fmt(quaternion(r))}">{inner}</body>'


def mjcf(robot, payload=None):
    """MJCF text: the base body welded to the world carrying the sensor site, one body per link
    with a hinge or slide joint along its joint frame's z, and the payload (if any) a jointless
    body inside the last. Inertias explicit; no geoms, no damping, armature, friction, contacts
    or limits."""
    base = robot.base
    parts = [
        f'<mujoco model="{robot.name}">',
        '<compiler angle="radian" autolimits="false" inertiafromgeom="false" balanceinertia="false"/>',
        f'<option gravity="{fmt(robot.gravity)}" timestep="0.001" integrator="RK4">',
        '<flag contact="disable" constraint="disable"/></option>',
        "<worldbody>",
        '<body name="base" pos="0 0 0">',
        inertial(base.mass, base.com, base.inertia) if base and base.mass > 0 else "",
        f'<site name="sensor" pos="{fmt(robot.sensor_origin)}" quat="{fmt(quaternion(robot.sensor_rotation))}"/>',
    ]
    for joint, ((r, p), link_pose) in zip(robot.joints, joint_frames(robot)):
        com, inertia = body_in_joint_frame(joint.link, link_pose)
        kind = "slide" if joint.prismatic else "hinge"
        parts += [
            f'<body name="{joint.name}" pos="{fmt(p)}" quat="{fmt(quaternion(r))}">',
            f'<joint name="{joint.name}" type="{kind}" axis="0 0 1" pos="0 0 0" damping="0" armature="0" frictionloss="0" limited="false"/>',
            inertial(joint.link.mass, com, inertia),
        ]
    if payload is not None:
        parts.append(payload_body(payload, link_pose))
    parts += ["</body>"] * robot.dof
    parts += [
        "</body>",
        "</worldbody>",
        '<sensor><force name="force" site="sensor"/><torque name="torque" site="sensor"/></sensor>',
        "</mujoco>",
    ]
    return "\n".join(parts)


class MujocoRobot:
    def __init__(self, robot, payload=None):
        self.robot = robot
        self.model = mujoco.MjModel.from_xml_string(mjcf(robot, payload))
        self.data = mujoco.MjData(self.model)

    def sensor_reading(self):
        """The force/torque sensor's reading (what the world exerts on the base, in {S})."""
        return self.data.sensordata[0:3].copy(), self.data.sensordata[3:6].copy()

    def forward(self, q, qd, tau):
        """Joint accelerations under the joint torques tau, nothing else acting."""
        d = self.data
        d.qpos[:] = q
        d.qvel[:] = qd
        d.qfrc_applied[:] = tau
        d.xfrc_applied[:] = 0
        mujoco.mj_forward(self.model, d)
        qdd = d.qacc.copy()
        d.qfrc_applied[:] = 0
        return qdd

    def joint_space(self, q, qd, tau):
        """Mass matrix (`mj_fullM`), qfrc_bias (C(q, qd) qd + g(q), the sign of Pinocchio's
        nonlinear effects: M qacc + qfrc_bias = qfrc_applied), gravity torques (qfrc_bias at
        qvel = 0) and qacc under qfrc_applied = tau; nothing passive acts (checked)."""
        model, d = self.model, self.data
        d.qpos[:] = q
        d.qvel[:] = 0
        d.qfrc_applied[:] = 0
        d.xfrc_applied[:] = 0
        mujoco.mj_forward(model, d)
        gravity = d.qfrc_bias.copy()
        d.qvel[:] = qd
        d.qfrc_applied[:] = tau
        mujoco.mj_forward(model, d)
        assert not np.any(d.qfrc_passive) and not np.any(d.qfrc_constraint), "passive or constraint forces"
        mass_matrix = np.zeros((model.nv, model.nv))
        mujoco.mj_fullM(model, d, mass_matrix)
        nle, qdd = d.qfrc_bias.copy(), d.qacc.copy()
        d.qfrc_applied[:] = 0
        return mass_matrix, nle, gravity, qdd

    def dynamics(self, q, qd, qdd):
        d = self.data
        d.qpos[:] = q
        d.qvel[:] = qd
        d.qacc[:] = qdd
        mujoco.mj_inverse(self.model, d)
        tau = d.qfrc_inverse.copy()
        # Interaction forces for this qacc, then the force/torque sensors.
        mujoco.mj_rnePostConstraint(self.model, d)
        mujoco.mj_sensorAcc(self.model, d)
        force, torque = self.sensor_reading()
        # MuJoCo reports what the parent (world) exerts on the base: ours is the opposite.
        return -force, -torque, tau
