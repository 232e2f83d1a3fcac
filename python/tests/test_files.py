"""Robots read as the `dh` command reads them: paths, bundled names, robot files and URDFs from
text, and every bad file a RobotFileError with the located message `dh check` prints."""

import re

import numpy as np
import pytest

import dh_dynamics as dh
from conftest import BUNDLED, ROOT, VALIDATION

PANDA_TEXT = (ROOT / "robots" / "franka_panda.yaml").read_text()
PANDA_URDF = VALIDATION / "urdf" / "panda_description" / "panda.urdf"


def test_bundled_names_paths_and_text_read_the_same_robot(tmp_path):
    assert dh.BUNDLED_ROBOTS == [p.name for p in BUNDLED]
    q = np.linspace(-1, 1, 7)
    by_name = dh.Robot("franka_panda.yaml")
    by_path = dh.Robot(ROOT / "robots" / "franka_panda.yaml")
    by_text = dh.Robot.from_str(PANDA_TEXT)
    for robot in (by_path, by_text):
        assert np.array_equal(robot.mass_matrix(q), by_name.mass_matrix(q))
    assert "bundled" in repr(by_name)
    # A file of that name in the working directory comes first.
    local = tmp_path / "franka_panda.yaml"
    local.write_text(PANDA_TEXT.replace("name: franka_panda", "name: local_panda"))
    with pytest.MonkeyPatch.context() as patch:
        patch.chdir(tmp_path)
        assert dh.Robot("franka_panda.yaml").name == "local_panda"


def test_a_bad_robot_file_is_located():
    # The third joint's link mass made negative: the message points at that value.
    lines = PANDA_TEXT.splitlines()
    masses = [i for i, line in enumerate(lines) if line.strip().startswith("mass:")]
    at = masses[2]
    column = lines[at].index("mass:") + len("mass: ") + 1
    lines[at] = lines[at].replace("mass: ", "mass: -", 1)
    with pytest.raises(dh.RobotFileError) as error:
        dh.Robot.from_str("\n".join(lines))
    message = str(error.value)
    assert re.match(rf"<string>:{at + 1}:{column}: joints\[2\]\.link\.mass: ", message), message
    assert error.value.file == "<string>"
    assert error.value.lines == message.splitlines()
    assert isinstance(error.value, ValueError)


def test_every_problem_is_reported(tmp_path):
    text = PANDA_TEXT.replace("convention: modified", "convention: sideways", 1)
    text = text.replace("type: revolute", "type: spherical", 1)
    path = tmp_path / "two_problems.yaml"
    path.write_text(text)
    with pytest.raises(dh.RobotFileError) as error:
        dh.Robot(path)
    assert len(error.value.lines) == 2, error.value.lines
    assert all(line.startswith(f"{path}:") for line in error.value.lines)


def test_unreadable_paths(tmp_path):
    with pytest.raises(dh.RobotFileError, match=r"^nowhere/robot\.yaml: cannot read the robot file: no such file"):
        dh.Robot("nowhere/robot.yaml")
    with pytest.raises(dh.RobotFileError, match="nor among the robot files bundled with dh-dynamics "
                                                r"\(franka_panda\.yaml, kuka_kr1000\.yaml, stanford_arm\.yaml\)"):
        dh.Robot("kuka.yaml")
    with pytest.raises(dh.RobotFileError, match="a directory"):
        dh.Robot(tmp_path)
    (tmp_path / "binary.yaml").write_bytes(b"\xff\xfe\x00")
    with pytest.raises(dh.RobotFileError, match="not UTF-8"):
        dh.Robot(tmp_path / "binary.yaml")


def test_urdfs_take_a_tip_and_locked_joints():
    # The Panda's second finger mimics the first: the message says how to lock it in Python.
    with pytest.raises(dh.RobotFileError, match=r'panda\.urdf:\d+:\d+: .*mimics joint `panda_finger_joint1`; '
                                                r'.*lock=\{"JOINT": POSITION\}'):
        dh.Robot(PANDA_URDF)
    fingers = {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0}
    robot = dh.Robot(PANDA_URDF, tip="panda_hand", lock=fingers)
    assert robot.dof == 7 and robot.joint_names[0] == "panda_joint1"
    # Opening one finger moves its mass: a different gravity moment (both, symmetrically, would not).
    opened = dh.Robot(PANDA_URDF, tip="panda_hand", lock={"panda_finger_joint1": 0.04, "panda_finger_joint2": 0.0})
    q = np.zeros(7)
    assert not np.allclose(opened.gravity_wrench(q), robot.gravity_wrench(q), rtol=0, atol=1e-9)
    with pytest.raises(dh.RobotFileError, match="no_such_joint"):
        dh.Robot(PANDA_URDF, lock={"no_such_joint": 0.0, **fingers})
    with pytest.raises(ValueError, match="not a finite number"):
        dh.Robot(PANDA_URDF, lock={"panda_finger_joint1": float("nan")})
    with pytest.raises(ValueError, match="a dict of joint names to positions"):
        dh.Robot(PANDA_URDF, lock={"panda_finger_joint1": "open"})
    with pytest.raises(dh.RobotFileError, match="are for a URDF's path"):
        dh.Robot("franka_panda.yaml", tip="panda_link7")
    with pytest.raises(ValueError, match="are for a URDF"):
        dh.Robot.from_str(PANDA_TEXT, lock=fingers)


def test_a_bad_urdf_is_located():
    text = PANDA_URDF.read_text()
    broken = text.replace('<mass value="', '<mass value="-', 1)
    line = next(i for i, l in enumerate(broken.splitlines()) if '<mass value="-' in l) + 1
    with pytest.raises(dh.RobotFileError) as error:
        dh.Robot.from_str(broken, tip="panda_hand", lock={"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0})
    assert error.value.lines[0].startswith(f"<string>:{line}:"), error.value.lines


def test_the_robot_file_round_trips():
    robot = dh.Robot("stanford_arm.yaml")
    again = dh.Robot.from_str(robot.to_robot_file())
    q = np.linspace(-1.0, 1.0, robot.dof)
    assert np.allclose(again.base_wrench(q, q, q), robot.base_wrench(q, q, q), rtol=1e-12, atol=1e-12)
    assert again.name == robot.name
    assert dh.Robot.from_str(robot.to_robot_file(name="renamed")).name == "renamed"
