"""The kinematics of dh_dynamics.Robot, batched, against Pinocchio's in the committed fixtures
(validation/make_kinematics_fixtures.py): each link frame and the flange as [R | o], the
flange's Jacobian and dJ/dt qd, on the bundled robots, the random chains and the robots with a
tool frame, to 1e-9 of each quantity's scale."""

import csv

import numpy as np
import pytest

import dh_dynamics as dh
from conftest import BUNDLED, RANDOM, ROOT, assert_close

FIXTURES = ROOT / "validation" / "fixtures" / "kinematics"
TOOL = sorted((ROOT / "tests" / "tool_robots").glob("*.yaml"))
CASES = [(p, FIXTURES / f"{p.stem}.csv") for p in BUNDLED]
CASES += [(p, FIXTURES / "random" / f"{p.stem}.csv") for p in RANDOM]
CASES += [(p, FIXTURES / "tool" / f"{p.stem}.csv") for p in TOOL]


def columns(rows, names):
    return np.array([[float(row[name]) for name in names] for row in rows])


def poses(rows, label):
    """(k, 3, 4) [R | o] from the fixture's rotation-then-origin columns."""
    r = columns(rows, [f"pin_{label}_r{a}{b}" for a in (1, 2, 3) for b in (1, 2, 3)]).reshape(-1, 3, 3)
    o = columns(rows, [f"pin_{label}_o{x}" for x in "xyz"]).reshape(-1, 3, 1)
    return np.concatenate([r, o], axis=2)


@pytest.mark.parametrize("path, fixture", CASES, ids=[p.stem for p, _ in CASES])
def test_kinematics_against_pinocchio(path, fixture):
    robot = dh.Robot(str(path))
    n = robot.dof
    with open(fixture) as f:
        rows = list(csv.DictReader(f))
    q = columns(rows, [f"q{i + 1}" for i in range(n)])
    qd = columns(rows, [f"qd{i + 1}" for i in range(n)])
    frames = np.stack([poses(rows, f"f{i + 1}") for i in range(n)], axis=1)
    assert_close(robot.forward_kinematics(q), frames, "forward_kinematics")
    assert_close(robot.flange_pose(q), poses(rows, "flange"), "flange_pose")
    jacobian = columns(rows, [f"pin_J{r}_{c}" for r in range(1, 7) for c in range(1, n + 1)]).reshape(-1, 6, n)
    assert_close(robot.flange_jacobian(q), jacobian, "flange_jacobian")
    assert_close(robot.flange_jacobian_dot_qd(q, qd), columns(rows, [f"pin_a{k}" for k in range(1, 7)]),
                 "flange_jacobian_dot_qd")
    # One state gives one result without the batch axis.
    assert robot.flange_pose(q[0]).shape == (3, 4)
    assert robot.forward_kinematics(q[0]).shape == (n, 3, 4)
