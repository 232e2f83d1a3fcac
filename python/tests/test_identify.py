"""dh_dynamics.identify on logs simulated by Pinocchio: the KUKA carrying an unknown body on its
flange, seen by the base sensor with an offset; the Panda's joint torques with the drives of
tests/drives/franka_panda_with_drives.yaml. The fit must find what Pinocchio put there; the
same log as arrays and as a CSV file gives the same fit; bad logs and settings raise."""

import json

import numpy as np
import pinocchio as pin
import pytest

import dh_dynamics as dh
import robot_file
from conftest import DRIVES, ROOT, VALIDATION
from engines import PinocchioRobot
from robot_file import Body

KUKA_FILE = ROOT / "robots" / "kuka_kr1000.yaml"
EXCITATION = VALIDATION / "identification" / "excitation.csv"  # `dh excite` of the KUKA, 100 Hz
OFFSET = np.array([12.0, -7.0, 30.0, 4.0, -2.5, 1.5])
# What the file does not know: 150 kg on the flange, off its axis.
UNKNOWN = Body(150.0, np.array([0.05, -0.03, 0.12]), np.diag([2.0, 3.0, 4.0]))


def excitation():
    data = np.loadtxt(EXCITATION, delimiter=",", skiprows=1)
    return data[:, 0], data[:, 1:7], data[:, 7:13], data[:, 13:19]


@pytest.fixture(scope="module")
def sensor_log():
    spec = robot_file.load(KUKA_FILE)
    truth = PinocchioRobot(spec, UNKNOWN)
    t, q, qd, qdd = excitation()
    wrench = np.array([np.concatenate(truth.dynamics(*s)[:2]) for s in zip(q, qd, qdd)]) + OFFSET
    return {"t": t, "q": q, "qd": qd, "qdd": qdd, "wrench": wrench}, spec.total_mass() + UNKNOWN.mass


@pytest.fixture(scope="module")
def sensor_fit(sensor_log):
    log, mass = sensor_log
    return dh.identify(dh.Robot(KUKA_FILE), log, total_mass=mass)


def test_the_sensor_fit_finds_the_unknown_body(sensor_log, sensor_fit):
    log, mass = sensor_log
    fit = sensor_fit
    report = fit.report
    assert fit.source == report["source"] == "sensor"
    assert report["training_rows"] + report["held_out_rows"] == len(log["t"])
    assert report["derivatives"] == "logged"
    held_out = report["residual_rms"]["held_out"]
    # The file's model misses the body by hundreds of newtons; the fit explains it.
    assert min(held_out["file"][:3]) > 100.0
    assert max(held_out["identified"]) < 1e-3 * max(held_out["file"])
    assert np.allclose(report["sensor_offset"], OFFSET, rtol=0, atol=1e-3)
    assert fit.robot.total_mass == pytest.approx(mass, rel=1e-9)
    # The identified robot predicts Pinocchio's truth at states it never saw.
    spec = robot_file.load(KUKA_FILE)
    truth = PinocchioRobot(spec, UNKNOWN)
    rng = np.random.default_rng(5)
    q, qd, qdd = rng.uniform(-1, 1, (3, 50, 6))
    expected = np.array([np.concatenate(truth.dynamics(*s)[:2]) for s in zip(q, qd, qdd)])
    error = np.abs(fit.robot.base_wrench(q, qd, qdd) - expected).max() / np.abs(expected).max()
    assert error < 1e-5, error
    assert report["base_parameters"]
    assert all(p["seen"] in ("identified", "confounded", "not excited") for p in report["base_parameters"])
    json.dumps(report)  # plain values only


def test_the_robot_file_text_is_the_identified_robot(sensor_fit):
    again = dh.Robot.from_str(sensor_fit.robot_file)
    assert again.name == "kuka_kr1000_titan_identified"
    q = np.linspace(-1, 1, 6)
    assert np.allclose(again.base_wrench(q, q, q), sensor_fit.robot.base_wrench(q, q, q), rtol=1e-9, atol=1e-9)
    assert "identified by `dh_dynamics.identify` from <arrays>" in sensor_fit.robot_file


def test_a_csv_file_gives_the_arrays_fit(tmp_path, sensor_log, sensor_fit):
    log, mass = sensor_log
    n = 6
    header = ["t"] + [f"{k}{i + 1}" for k in ("q", "qd", "qdd") for i in range(n)] + ["fx", "fy", "fz", "mx", "my", "mz"]
    table = np.column_stack([log["t"], log["q"], log["qd"], log["qdd"], log["wrench"]])
    path = tmp_path / "log.csv"
    with open(path, "w") as f:
        f.write(",".join(header) + "\n")
        for row in table:
            f.write(",".join(repr(float(v)) for v in row) + "\n")
    from_file = dh.identify(dh.Robot(KUKA_FILE), path, total_mass=mass)
    ours, theirs = dict(from_file.report), dict(sensor_fit.report)
    ours.pop("notes"), theirs.pop("notes")  # the file's lists the digits q is written with
    assert ours == theirs
    assert f"from {path}" in from_file.robot_file


def test_the_torque_fit_finds_the_drives():
    """The Panda moved by a sum of sines; its joint torques by Pinocchio's rnea under the drive
    file's armature plus its friction law; identified from the plain Panda (no drives)."""
    drives_file = next(p for p in DRIVES if "franka_panda" in p.stem)
    spec = robot_file.load(drives_file)
    truth = PinocchioRobot(spec)
    truth.model.armature = np.array([j.drive[0] for j in spec.joints])
    truth.data = truth.model.createData()
    t = np.arange(0.0, 40.0, 0.01)
    rng = np.random.default_rng(3)
    amplitude, frequency, phase = rng.uniform(0.2, 0.8, (3, 7, 4))
    frequency = frequency * 2.0
    w = 2 * np.pi * frequency
    q = np.einsum("jh,tjh->tj", amplitude, np.sin(w * t[:, None, None] + phase))
    qd = np.einsum("jh,tjh->tj", amplitude * w, np.cos(w * t[:, None, None] + phase))
    qdd = np.einsum("jh,tjh->tj", -amplitude * w * w, np.sin(w * t[:, None, None] + phase))
    friction = np.array([[robot_file.friction_torque(j.drive, v) for j, v in zip(spec.joints, row)] for row in qd])
    tau = np.array([pin.rnea(truth.model, truth.data, *s) for s in zip(q, qd, qdd)]) + friction
    fit = dh.identify(dh.Robot("franka_panda.yaml"), {"t": t, "q": q, "qd": qd, "qdd": qdd, "tau": tau})
    report = fit.report
    assert fit.source == "torques"
    held_out = report["residual_rms"]["held_out"]
    assert max(held_out["identified"]) < 1e-3 * max(held_out["file"])
    # The drives' linear terms come back (the smoothing is searched on a grid).
    for drive, joint in zip(report["drives"], spec.joints):
        armature, viscous, coulomb, offset, _ = joint.drive
        assert drive["armature"] == pytest.approx(armature, abs=1e-3 + 1e-2 * armature), drive
        assert drive["viscous"] == pytest.approx(viscous, abs=1e-2), drive
        assert drive["coulomb"] == pytest.approx(coulomb, abs=1e-2), drive
    again = dh.Robot.from_str(fit.robot_file)
    assert np.allclose(again.drive_torques(q[:100], qd[:100], qdd[:100]), tau[:100],
                       rtol=0, atol=1e-2 * np.abs(tau).max())


def test_bad_logs_raise_log_errors(tmp_path, sensor_log):
    log, _ = sensor_log
    robot = dh.Robot(KUKA_FILE)
    bad = dict(log, q=log["q"].copy())
    bad["q"][40, 1] = np.nan
    with pytest.raises(dh.LogError) as error:
        dh.identify(robot, bad)
    assert str(error.value) == "<arrays>:40: column `q2`: `NaN` is not a finite number"
    assert (error.value.file, error.value.line) == ("<arrays>", 40)
    path = tmp_path / "short.csv"
    path.write_text("t,q1,q2,q3,q4,q5,q6,fx,fy,fz,mx,my,mz\n0,0,0,0,0,0,0,1,2,3,4,5,6\n0.01,0,0,0,0,0,x,1,2,3,4,5,6\n")
    with pytest.raises(dh.LogError, match=rf"^{path}:3: column `q6`: `x` is not a finite number"):
        dh.identify(robot, path)
    with pytest.raises(dh.LogError, match="cannot read the log: no such file"):
        dh.identify(robot, tmp_path / "missing.csv")
    with pytest.raises(ValueError, match=rf"q: expected shape \({len(log['t'])}, 6\) \(a row per time stamp of t\)"):
        dh.identify(robot, dict(log, q=log["q"][:-1]))
    with pytest.raises(ValueError, match="unknown key `wrenches`"):
        dh.identify(robot, {"wrenches": log["wrench"], **log})
    with pytest.raises(dh.LogError, match="neither the sensor's readings"):
        dh.identify(robot, {"t": log["t"], "q": log["q"]})


def test_bad_settings_raise_identification_errors(sensor_log):
    log, _ = sensor_log
    robot = dh.Robot(KUKA_FILE)
    with pytest.raises(dh.IdentificationError, match="held-out fraction"):
        dh.identify(robot, log, held_out=1.5)
    with pytest.raises(dh.IdentificationError, match="sigma takes one value, two"):
        dh.identify(robot, log, sigma=[1, 2, 3])
    with pytest.raises(dh.IdentificationError, match='source must be "sensor" or "torques"'):
        dh.identify(robot, log, source="both")
    with pytest.raises(dh.IdentificationError, match="no joint torques"):
        dh.identify(robot, log, source="torques")
    with pytest.raises(dh.IdentificationError, match="carries a payload"):
        dh.identify(robot.with_payload(1.0, [0, 0, 0], [0] * 6), log)
    with pytest.raises(dh.IdentificationError, match="choose what to fit"):
        dh.identify(robot, dict(log, tau=np.zeros_like(log["q"])))
