"""The URDFs of validation/urdf/ (example-robot-data's arms and the synthetic corner cases) read
by dh_dynamics.Robot, against Pinocchio's own URDF parser as validation/make_urdf_fixtures.py
sets it up (the chain to the same tip, the same joints locked, {S} the root link's frame):
every dynamics function, batched, to 1e-9."""

import numpy as np
import pinocchio as pin
import pytest

import dh_dynamics as dh
from conftest import VALIDATION, assert_close, random_states
from make_urdf_fixtures import ROBOTS, PinocchioUrdf, Urdf

STATES = 20


@pytest.fixture(params=ROBOTS, ids=lambda r: pathlib_stem(r[0]), scope="module")
def case(request):
    file, _, tip, locked = request.param
    path = VALIDATION / "urdf" / file
    urdf = Urdf(path.read_text(), tip, locked)
    reference = PinocchioUrdf(path, urdf)
    robot = dh.Robot(path, tip=tip, lock={joint: 0.0 for joint in locked}, name=robot_name(urdf))
    prismatic = [j.get("type") == "prismatic" for j in urdf.moving]
    states = random_states(robot.dof, STATES, seed=20271106 + robot.dof, prismatic=prismatic)
    return robot, urdf, reference, states, (path, tip, locked)


def robot_name(urdf):
    """A name for the URDFs whose own makes no Rust type name (`2dof_planar`), else None."""
    return f"urdf_{urdf.name}" if urdf.name[0].isdigit() else None


def pathlib_stem(file):
    return file.rsplit("/", 1)[-1].removesuffix(".urdf")


def test_chain(case):
    robot, urdf, reference, _, _ = case
    assert robot.joint_names == [j.get("name") for j in urdf.moving]
    assert robot.total_mass == pytest.approx(urdf.total_mass(), rel=1e-12)


def test_against_pinocchio(case):
    robot, urdf, reference, (q, qd, qdd), _ = case
    model, data = reference.model, reference.data
    zero = np.zeros(robot.dof)
    expected = {name: [] for name in ("base_wrench", "gravity_wrench", "joint_torques", "mass_matrix",
                                      "bias_torques", "gravity_torques", "coriolis_torques", "forward_dynamics")}
    tau = np.zeros_like(q)
    for k in range(STATES):
        f, m, t = reference.dynamics(q[k], qd[k], qdd[k])
        gf, gm, _ = reference.dynamics(q[k], zero, zero)
        config = reference.q(q[k])
        expected["base_wrench"].append(np.concatenate([f, m]))
        expected["gravity_wrench"].append(np.concatenate([gf, gm]))
        expected["joint_torques"].append(t)
        expected["mass_matrix"].append(pin.crba(model, data, config).copy())
        expected["bias_torques"].append(pin.nonLinearEffects(model, data, config, qd[k]).copy())
        expected["gravity_torques"].append(pin.computeGeneralizedGravity(model, data, config).copy())
        expected["coriolis_torques"].append(pin.computeCoriolisMatrix(model, data, config, qd[k]) @ qd[k])
        tau[k] = t
        expected["forward_dynamics"].append(pin.aba(model, data, config, qd[k], t).copy())
    ours = {
        "base_wrench": robot.base_wrench(q, qd, qdd),
        "gravity_wrench": robot.gravity_wrench(q),
        "joint_torques": robot.joint_torques(q, qd, qdd),
        "mass_matrix": robot.mass_matrix(q),
        "bias_torques": robot.bias_torques(q, qd),
        "gravity_torques": robot.gravity_torques(q),
        "coriolis_torques": robot.coriolis_torques(q, qd),
        # Pinocchio's torques for qdd: the accelerations must come back.
        "forward_dynamics": robot.forward_dynamics(q, qd, tau),
    }
    aba = np.array(expected.pop("forward_dynamics"))
    for name, values in expected.items():
        assert_close(ours[name], np.array(values), f"{urdf.name}: {name}")
    # Light links make qdd sensitive to the torques' last bits (1e-12 N*m of rnea's moves the
    # so101's qdd by 1e-8): forward dynamics is checked as a solution of Pinocchio's equations,
    # M(q) qdd + nle(q, qd) = tau, to 1e-9 of the torques' scale,
    residual = np.einsum("kij,kj->ki", np.array(expected["mass_matrix"]), ours["forward_dynamics"]) \
        + np.array(expected["bias_torques"])
    assert_close(residual, tau, f"{urdf.name}: M forward_dynamics + nle against rnea's torques")
    # and against Pinocchio's aba (of the same torques) to 1e-9 of the scale, beyond what the
    # two models' torques for one qdd differ by explains: ||M^-1|| |tau_ours - tau_pin| per state.
    ours_tau = robot.joint_torques(q, qd, qdd)
    explained = np.array([np.linalg.norm(np.linalg.inv(m), 2) * np.linalg.norm(a - b)
                          for m, a, b in zip(expected["mass_matrix"], ours_tau, tau)])
    scale = max(1.0, float(np.max(np.abs(aba))))
    beyond = np.max(np.abs(ours["forward_dynamics"] - aba), axis=1) - 2 * explained
    assert np.max(beyond) <= 1e-9 * scale, f"{urdf.name}: forward_dynamics against aba"


def test_from_str_reads_the_same_robot(case):
    robot, urdf, _, (q, qd, qdd), (path, tip, locked) = case
    again = dh.Robot.from_str(path.read_text(), tip=tip, lock={joint: 0.0 for joint in locked},
                              name=robot_name(urdf))
    assert np.array_equal(again.base_wrench(q, qd, qdd), robot.base_wrench(q, qd, qdd))
