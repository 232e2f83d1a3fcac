"""Every function of dh_dynamics.Robot against Pinocchio, batched, on the bundled robots, the
random chains and the robot with drives: the robot files mapped to Pinocchio by the validation
harness (validation/engines.py, reading them with validation/robot_file.py), with and without
a payload, to 1e-9 of each quantity's scale."""

import numpy as np
import pinocchio as pin
import pytest

import dh_dynamics as dh
import robot_file
from conftest import BUNDLED, DRIVES, RANDOM, assert_close, random_states
from engines import PinocchioRobot, to_sensor
from robot_file import Body, joint_frames

STATES = 25
FILES = BUNDLED + RANDOM + DRIVES


def random_payload(rng, robot):
    """A physically possible body about {N}: its mass a tenth of the robot's or less, its
    centre of mass within 0.3 m, its inertia from three principal moments that satisfy the
    triangle inequality, turned at random. Returned as (mass, com, [xx, yy, zz, xy, xz, yz])
    and as the harness's Body."""
    mass = rng.uniform(0.05, 0.1) * robot.total_mass()
    com = rng.uniform(-0.3, 0.3, 3)
    a, b = rng.uniform(0.1, 1.0, 2)
    principal = np.array([a, b, rng.uniform(abs(a - b), a + b)]) * mass * 0.01
    rotation, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    tensor = rotation @ np.diag(principal) @ rotation.T
    six = [tensor[0, 0], tensor[1, 1], tensor[2, 2], tensor[0, 1], tensor[0, 2], tensor[1, 2]]
    return (mass, com, six), Body(mass, com, tensor)


class Reference:
    """Pinocchio's answers for one robot file, with or without a payload."""

    def __init__(self, spec, payload=None):
        self.spec = spec
        self.pin = PinocchioRobot(spec, payload)
        self.model, self.data = self.pin.model, self.pin.data
        self.armature = np.array([j.drive[0] for j in spec.joints])
        self.with_rotors = self.model.copy()
        self.with_rotors.armature = self.armature
        self.rotor_data = self.with_rotors.createData()

    def friction(self, qd):
        return np.array([robot_file.friction_torque(j.drive, v) for j, v in zip(self.spec.joints, qd)])

    def each(self, function, *arrays):
        return np.array([function(*row) for row in zip(*arrays)])

    def base_wrench(self, q, qd, qdd):
        return self.each(lambda *s: np.concatenate(self.pin.dynamics(*s)[:2]), q, qd, qdd)

    def joint_torques(self, q, qd, qdd):
        return self.each(lambda *s: pin.rnea(self.model, self.data, *s).copy(), q, qd, qdd)

    def base_momentum(self, q, qd):
        """Pinocchio's centroidal momentum (about the centre of mass, world axes) moved to the
        origin of {S} and into its axes, as a wrench is moved."""
        def one(q, qd):
            h = pin.computeCentroidalMomentum(self.model, self.data, q, qd)
            linear = h.linear.copy()
            angular = h.angular + np.cross(self.data.com[0], linear)
            return np.concatenate(to_sensor(self.spec, linear, angular))
        return self.each(one, q, qd)

    def drive_torques(self, q, qd, qdd):
        """Pinocchio's rnea under model.armature, plus the format's friction law."""
        return self.each(lambda q, qd, qdd: pin.rnea(self.with_rotors, self.rotor_data, q, qd, qdd)
                         + self.friction(qd), q, qd, qdd)

    def mass_matrix(self, q):
        return self.each(lambda q: self.pin.joint_space(q, q * 0, q * 0)[0], q)

    def bias_torques(self, q, qd):
        return self.each(lambda q, qd: pin.nonLinearEffects(self.model, self.data, q, qd).copy(), q, qd)

    def coriolis_torques(self, q, qd):
        return self.each(lambda q, qd: pin.computeCoriolisMatrix(self.model, self.data, q, qd) @ qd, q, qd)

    def gravity_torques(self, q):
        return self.each(lambda q: pin.computeGeneralizedGravity(self.model, self.data, q).copy(), q)

    def forward_dynamics(self, q, qd, tau):
        return self.each(lambda *s: pin.aba(self.model, self.data, *s).copy(), q, qd, tau)

    def drive_forward_dynamics(self, q, qd, tau):
        """Pinocchio's aba under model.armature, of the torques less friction."""
        return self.each(lambda q, qd, tau: pin.aba(self.with_rotors, self.rotor_data, q, qd,
                                                    tau - self.friction(qd)).copy(), q, qd, tau)

    def in_sensor_frame(self, point):
        return self.spec.sensor_rotation.T @ (point - self.spec.sensor_origin)

    def joint_axes(self, q):
        """Each joint frame's origin and z axis in {S}, by Pinocchio's forward kinematics."""
        rows = []
        for state in q:
            pin.forwardKinematics(self.model, self.data, state)
            axes = []
            for i in range(self.spec.dof):
                placement = self.data.oMi[i + 1]
                axes.append(np.concatenate([self.in_sensor_frame(placement.translation),
                                            self.spec.sensor_rotation.T @ placement.rotation[:, 2]]))
            rows.append(axes)
        return np.array(rows)

    def capsules(self, q):
        """Each capsule's end points (given in its link's D-H frame) in {S}."""
        rows = []
        frames = joint_frames(self.spec)
        for state in q:
            pin.forwardKinematics(self.model, self.data, state)
            ends = []
            for i, (joint, (_, (r, p))) in enumerate(zip(self.spec.joints, frames)):
                if joint.capsule is None:
                    continue
                placement = self.data.oMi[i + 1]
                points = [placement.act(p + r @ joint.capsule[end]) for end in ("from", "to")]
                ends.append(np.concatenate([self.in_sensor_frame(x) for x in points]))
            rows.append(np.array(ends).reshape(-1, 6))
        return np.array(rows)


@pytest.fixture(params=FILES, ids=lambda p: p.stem, scope="module")
def case(request):
    """The robot as dh_dynamics reads it, as the harness reads it, and random states."""
    spec = robot_file.load(request.param)
    robot = dh.Robot(request.param)
    prismatic = [j.prismatic for j in spec.joints]
    q, qd, qdd = random_states(spec.dof, STATES, seed=20271105 + spec.dof, prismatic=prismatic)
    rng = np.random.default_rng(7 + spec.dof)
    tau = rng.uniform(-1.0, 1.0, (STATES, spec.dof)) * max(1.0, spec.total_mass())
    return robot, spec, (q, qd, qdd, tau)


def test_properties(case):
    robot, spec, _ = case
    assert robot.dof == spec.dof
    assert robot.name == spec.name
    assert robot.joint_names == [j.name for j in spec.joints]
    assert robot.joint_types == ["prismatic" if j.prismatic else "revolute" for j in spec.joints]
    assert robot.total_mass == pytest.approx(spec.total_mass(), rel=1e-15)
    assert_close(robot.gravity, spec.gravity, "gravity")
    assert robot.capsule_links == [i for i, j in enumerate(spec.joints) if j.capsule is not None]
    assert_close(robot.capsule_radii, [j.capsule["radius"] for j in spec.joints if j.capsule], "radii")
    assert robot.payload is None


def compare_all(robot, reference, states, label):
    """Every function of `robot`, batched, against `reference`'s loop over the states."""
    q, qd, qdd, tau = states
    zero = np.zeros_like(q)
    checks = {
        "base_wrench": (robot.base_wrench(q, qd, qdd), reference.base_wrench(q, qd, qdd)),
        "gravity_wrench": (robot.gravity_wrench(q), reference.base_wrench(q, zero, zero)),
        "joint_torques": (robot.joint_torques(q, qd, qdd), reference.joint_torques(q, qd, qdd)),
        "base_momentum": (robot.base_momentum(q, qd), reference.base_momentum(q, qd)),
        "drive_torques": (robot.drive_torques(q, qd, qdd), reference.drive_torques(q, qd, qdd)),
        "mass_matrix": (robot.mass_matrix(q), reference.mass_matrix(q)),
        "bias_torques": (robot.bias_torques(q, qd), reference.bias_torques(q, qd)),
        "coriolis_torques": (robot.coriolis_torques(q, qd), reference.coriolis_torques(q, qd)),
        "gravity_torques": (robot.gravity_torques(q), reference.gravity_torques(q)),
        "forward_dynamics": (robot.forward_dynamics(q, qd, tau), reference.forward_dynamics(q, qd, tau)),
        "drive_forward_dynamics": (robot.drive_forward_dynamics(q, qd, tau),
                                   reference.drive_forward_dynamics(q, qd, tau)),
    }
    wrench, torques = robot.base_wrench_and_joint_torques(q, qd, qdd)
    checks["base_wrench_and_joint_torques (wrench)"] = (wrench, checks["base_wrench"][1])
    checks["base_wrench_and_joint_torques (torques)"] = (torques, checks["joint_torques"][1])
    for name, (ours, theirs) in checks.items():
        # Accelerations scale with the inverse of the smallest inertia: relative to their own
        # magnitude, like every other quantity.
        assert_close(ours, theirs, f"{label}: {name}")


def test_against_pinocchio(case):
    robot, spec, states = case
    compare_all(robot, Reference(spec), states, spec.name)


def test_with_a_payload_against_pinocchio(case):
    robot, spec, states = case
    rng = np.random.default_rng(11 + spec.dof)
    (mass, com, inertia), body = random_payload(rng, spec)
    carrying = robot.with_payload(mass, com, inertia)
    assert carrying.total_mass == robot.total_mass
    compare_all(carrying, Reference(spec, body), states, f"{spec.name} with a payload")


def test_payload_regressor_against_pinocchio(case):
    """Y(q, qd, qdd) p is what the payload adds to Pinocchio's base wrench."""
    robot, spec, (q, qd, qdd, _) = case
    rng = np.random.default_rng(13 + spec.dof)
    (mass, com, inertia), body = random_payload(rng, spec)
    carrying = robot.with_payload(mass, com, inertia)
    regressor = robot.payload_regressor(q, qd, qdd)
    assert regressor.shape == (STATES, 6, 10)
    added = Reference(spec, body).base_wrench(q, qd, qdd) - Reference(spec).base_wrench(q, qd, qdd)
    assert_close(regressor @ carrying.payload, added, "payload_regressor @ p")
    # The regressor does not depend on the payload carried.
    assert_close(carrying.payload_regressor(q, qd, qdd), regressor, "the regressor with a payload", 0.0)


def test_kinematics_against_pinocchio(case):
    robot, spec, (q, _, _, _) = case
    reference = Reference(spec)
    ours, theirs = robot.joint_axes(q), reference.joint_axes(q)
    assert ours.shape == theirs.shape
    assert_close(ours[..., 3:], theirs[..., 3:], f"{spec.name}: joint_axes' directions")
    # The point is any on the axis (what a lever arm needs): on Pinocchio's line.
    off_line = np.cross(ours[..., :3] - theirs[..., :3], theirs[..., 3:])
    assert_close(off_line, np.zeros_like(off_line), f"{spec.name}: joint_axes' points off the axis")
    capsules = robot.capsules(q)
    assert capsules.shape == (STATES, len(robot.capsule_links), 6)
    if robot.capsule_links:
        assert_close(capsules, reference.capsules(q), f"{spec.name}: capsules")


def test_one_state_is_the_batch_row(case):
    """(N,) inputs give the (k, N) batch's row, shaped without the leading axis."""
    robot, spec, (q, qd, qdd, tau) = case
    n = spec.dof
    for k in (0, STATES - 1):
        assert np.array_equal(robot.base_wrench(q[k], qd[k], qdd[k]), robot.base_wrench(q, qd, qdd)[k])
        assert np.array_equal(robot.mass_matrix(q[k]), robot.mass_matrix(q)[k])
        assert robot.mass_matrix(q[k]).shape == (n, n)
        assert np.array_equal(robot.forward_dynamics(q[k], qd[k], tau[k]), robot.forward_dynamics(q, qd, tau)[k])
        assert robot.joint_axes(q[k]).shape == (n, 6)
        wrench, torques = robot.base_wrench_and_joint_torques(q[k], qd[k], qdd[k])
        assert wrench.shape == (6,) and torques.shape == (n,)
