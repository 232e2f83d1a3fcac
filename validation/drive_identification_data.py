"""Joint-torque logs, as robot controllers write them, for evaluating identification from the
drives (`dh identify --from torques`; docs/identification.md, "From the joint torques").

Two robots, each simulated by MuJoCo (RK4 at 0.1 ms; the controller runs at 1 kHz, its
computed-torque feed-forward by the robot file's model at the middle of each 1 ms hold plus PD
of about 10 Hz bandwidth, as in collision_data.py) with links off their file (every link's
mass by up to 5 %, centre of mass by up to 20 mm, principal moments by up to 20 %:
`perturbed`, as identification_data.py's) and drives the file does not know:

  panda  robots/franka_panda.yaml, with drives of a real Panda's size, drawn per joint
         (uniform): Coulomb friction 0.3 to 1.3 N*m turning over a smoothing of 0.02 to
         0.08 rad/s, viscous 0.03 to 0.2 N*m*s/rad, offset +-0.05 N*m, armature 0.1 to 0.3
         kg*m^2 (joints 1-4) and 0.03 to 0.1 (joints 5-7). The logged torque is the drives'
         torque with Gaussian noise of 0.05 N*m (joints 1-4) and 0.03 N*m (5-7), written with
         6 significant digits; q with 6.
  kuka   robots/kuka_kr1000.yaml with motor-side torques: a KUKA controller logs each motor's
         current, and the joint's torque is current x torque constant x gear ratio. That is
         the torque the motor applies, ahead of its rotor and gear: it moves the links, the
         rotor (whose inertia J reflects through the gear as the armature J r^2) and
         overcomes the friction of motor and gear (reflected: Coulomb and offset times r,
         viscous times r^2, smoothing over r). So the drive law holds for it as for the
         Panda, with drive terms that are large beside the links' (the rotors dominate the
         wrist). Drawn per joint at the motor: Coulomb 0.8 to 2.4 N*m over 2 to 6 rad/s,
         viscous 0.002 to 0.006 N*m*s/rad, offset +-0.2 N*m; rotor inertias, gear ratios,
         torque constants and the converters' ranges are fixed (below). The current is read
         with Gaussian noise of 0.05 A and a 16-bit converter over +-the drive's peak
         current, then multiplied back (index.json: per joint the torque noise this gives,
         and the quantisation step); q with 5 significant digits.

MuJoCo's joint `armature` is the drives' armature (it adds it to the mass matrix's diagonal:
tau += armature * qdd). The friction follows the robot file's law,
tau_f = viscous * qd + coulomb * tanh(qd / smoothing) + offset, which is not MuJoCo's
`frictionloss` (a constraint, not a smooth function of qd) nor its `damping` alone: it is
applied as a generalised force, -tau_f at the joint velocity of each 0.1 ms step (held over
it), so that at every step's start tau_drive = M(q) qdd + h(q, qd) + armature qdd + tau_f(qd)
with qdd the acceleration over that step. Checked on the held-out rows against Pinocchio
(`rnea` with `model.armature`, plus the law): the truth columns agree to 1e-9 of each joint's
largest torque, or the script stops.

The Panda's log is taken to hold its drives' torque, the issue's drive model with its armature
(as a motor current would give it); a real Panda's link-side torque sensors sit after the gear
and would not see the rotors.

Each log has the warts of a real controller's log (docs/identification.md, section 3):
  - time stamps 0.7 to 1.3 ms apart (uniform on the simulation's 0.1 ms grid), and every
    300th row or so 2 to 9 ms after the one before (the logger stalled); each row holds the
    robot's state and torque at its own time stamp;
  - about one row in a hundred repeats the previous row's q and qd as written (the logger
    missed a cycle) under its own time stamp and with its own, real torque reading;
  - positions rounded to 6 (Panda) or 5 (KUKA) significant digits, qd and tau to 6;
  - qd is the robot's own velocity estimate: the true joint velocity through a first-order
    low-pass of 1 ms time constant (a lag of about 1 ms), not a difference of q.

Per robot, in validation/drive_identification/:
  <robot>_training.csv  15 s of excitation, after 1 s to settle: columns t, q1..qN, qd1..qN,
                        tau1..tauN (the log a user would hand `dh identify`). The Panda's
                        excitation is the trajectory `dh excite` designed for its file
                        (panda_excitation.csv: `dh excite robots/franka_panda.yaml --seconds 17
                        --rate 100`), the KUKA's validation/identification/excitation.csv
                        (cubic Hermite between the 100 Hz rows, identification_data.py's);
  <robot>_held_out.csv  6 s of another motion, never trained on: point-to-point moves with
                        rests (the Panda's four poses below; the KUKA's pick and place of
                        collision_data.py), after 1 s to settle; the same columns, then the
                        truth at each row's time, which the log reader ignores: tau_true1..N
                        (the drives' torque without noise or quantisation), q_true1..N,
                        qd_true1..N, qdd_true1..N (the simulated state, unrounded, and of a
                        repeated row its own).
index.json: per robot the files, rows, the simulated links (mass, com, inertia about the com in
the link frame) and drives (armature, viscous, coulomb, offset, smoothing, joint side), the
torque noise per joint, the warts (counts of repeated rows and stalls, digits, the velocity
filter) and, for the KUKA, the motor data.

    python drive_identification_data.py [--out DIR]
"""

import argparse
import copy
import json
import math
import pathlib

import mujoco
import numpy as np

import collision_data as cd
import identification_data
import robot_file
from engines import MujocoRobot, PinocchioRobot

ROOT = pathlib.Path(__file__).resolve().parent.parent
OUT = ROOT / "validation" / "drive_identification"
SUBSTEP = 1e-4  # the simulation's step, s
CYCLE = 10  # substeps per controller cycle (1 kHz)
SETTLE_S = 1.0
TRAINING_S = 15.0
HELD_OUT_S = 6.0
VELOCITY_FILTER_S = 1e-3  # the robot's velocity estimate: first-order low-pass, time constant
STEP_JITTER = (7, 13)  # substeps between rows, uniform
STALL_EVERY = 300  # a stall about this often
STALL = (20, 90)  # substeps of a stall
REPEAT_EVERY = 100  # a repeated row about this often
DEG = math.pi / 180

PANDA_NOISE = [0.05, 0.05, 0.05, 0.05, 0.03, 0.03, 0.03]  # N*m
PANDA_POSES = [[0, -20, 10, -50, 0, 40, 20], [30, 10, -20, -20, 30, 10, 50],
               [-10, 30, 15, -45, 0, 50, -10], [-35, 0, -15, -10, 10, 20, 25]]  # deg
PANDA_MOVE, PANDA_DWELL = 1.3, 0.2  # s: 6 s a cycle, joints within 1.0 rad/s and 2.4 rad/s^2

# The KUKA's drives at the motor: rotor inertia (kg*m^2), gear ratio, torque constant (N*m/A),
# the converter's range (+-A, 16 bits) and the current noise (A).
KUKA_ROTOR = [0.012, 0.012, 0.012, 0.004, 0.004, 0.002]
KUKA_GEAR = [250.0, 250.0, 250.0, 200.0, 200.0, 160.0]
KUKA_TORQUE_CONSTANT = [2.6, 2.6, 2.6, 2.0, 2.0, 1.5]
KUKA_PEAK_CURRENT = [120.0, 120.0, 120.0, 60.0, 60.0, 40.0]
KUKA_CURRENT_NOISE = 0.05
CONVERTER_BITS = 16


def perturbed(robot, rng):
    """A copy with masses off by up to 5 %, centres of mass by up to 20 mm (a random direction)
    and each principal moment by up to 20 % (the axes kept), as identification_data.py's; the
    moments are drawn again until the body is possible with a margin (the Panda's first link
    is a thin rod, whose moments the equality that function falls back on leaves for MuJoCo
    to refuse by a rounding)."""
    robot = copy.deepcopy(robot)
    for joint in robot.joints:
        link = joint.link
        link.mass *= 1.0 + rng.uniform(-0.05, 0.05)
        offset = rng.normal(size=3)
        link.com = link.com + offset / np.linalg.norm(offset) * rng.uniform(0.0, 0.020)
        moments, axes = np.linalg.eigh(link.inertia)
        while True:
            scaled = moments * (1.0 + rng.uniform(-0.2, 0.2, size=3))
            low, middle, high = np.sort(scaled)
            if low + middle >= high * (1 + 1e-6):
                break
        link.inertia = axes @ np.diag(scaled) @ axes.T
    return robot


def panda_drives(n, rng):
    """(armature, viscous, coulomb, offset, smoothing) per joint, joint side."""
    out = []
    for i in range(n):
        armature = rng.uniform(0.1, 0.3) if i < 4 else rng.uniform(0.03, 0.1)
        out.append((armature, rng.uniform(0.03, 0.2), rng.uniform(0.3, 1.3), rng.uniform(-0.05, 0.05),
                    rng.uniform(0.02, 0.08)))
    return out


def kuka_drives(rng):
    """The motor's terms through its gear: armature J r^2, viscous r^2, Coulomb and offset r,
    smoothing 1 / r."""
    out = []
    for rotor, r in zip(KUKA_ROTOR, KUKA_GEAR):
        viscous, coulomb, offset = rng.uniform(0.002, 0.006), rng.uniform(0.8, 2.4), rng.uniform(-0.2, 0.2)
        out.append((rotor * r * r, viscous * r * r, coulomb * r, offset * r, rng.uniform(2.0, 6.0) / r))
    return out


def point_to_point(poses, move, dwell):
    """Cyclic quintic moves between poses (deg) with rests at each, any number of joints."""
    poses = [np.array(p) * DEG for p in poses]
    period = len(poses) * (move + dwell)

    def at(t):
        t = t % period
        k = int(t // (move + dwell))
        local = t - k * (move + dwell)
        q0, q1 = poses[k], poses[(k + 1) % len(poses)]
        if local < dwell:
            return q0.copy(), np.zeros_like(q0), np.zeros_like(q0)
        return cd.quintic(q0, q1, move, local - dwell)

    return at


class DriveSimulation:
    """The simulated robot (links off the file, drives) under the controller, which knows the
    file's model only."""

    def __init__(self, file_robot, simulated, drives, trajectory):
        self.trajectory = trajectory
        self.sim = MujocoRobot(simulated)
        self.planner = MujocoRobot(file_robot)
        m, d = self.sim.model, self.sim.data
        m.opt.timestep = SUBSTEP
        m.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
        self.armature = np.array([x[0] for x in drives])
        m.dof_armature[:] = self.armature
        self.drives = drives
        q0, qd0, _ = trajectory(0.0)
        d.qpos[:] = q0
        d.qvel[:] = qd0
        mujoco.mj_forward(m, d)
        full = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, full)
        inertia = np.diag(full).copy()
        self.kp = inertia * cd.SERVO_RAD_S**2
        self.kd = inertia * 2 * cd.SERVO_RAD_S
        self.steps = 0
        self.tau = np.zeros(m.nv)
        self.velocity = qd0.copy()  # the robot's own estimate
        self.filter = 1.0 - math.exp(-SUBSTEP / VELOCITY_FILTER_S)

    def friction(self, qd):
        return np.array([robot_file.friction_torque(drive, v) for drive, v in zip(self.drives, qd)])

    def time(self):
        return self.steps * SUBSTEP

    def control(self):
        """At each cycle's start: feed-forward of the desired motion at the middle of the cycle
        by the file's model, plus PD on the tracking error now."""
        d = self.sim.data
        t = self.time()
        qr, qdr, _ = self.trajectory(t)
        _, _, ff = self.planner.dynamics(*self.trajectory(t + CYCLE * SUBSTEP / 2))
        self.tau = ff + self.kp * (qr - d.qpos) + self.kd * (qdr - d.qvel)

    def state(self):
        """The drives' torque now and the simulated state: q, qd, qdd over the coming step."""
        m, d = self.sim.model, self.sim.data
        d.qfrc_applied[:] = self.tau - self.friction(d.qvel)
        mujoco.mj_forward(m, d)
        return self.tau.copy(), d.qpos.copy(), d.qvel.copy(), d.qacc.copy()

    def step(self):
        m, d = self.sim.model, self.sim.data
        if self.steps % CYCLE == 0:
            self.control()
        d.qfrc_applied[:] = self.tau - self.friction(d.qvel)
        mujoco.mj_step(m, d)
        self.steps += 1
        self.velocity += self.filter * (d.qvel - self.velocity)


def significant(x, digits):
    return f"{x:.{digits}g}"


class Logger:
    """Writes the rows of a run as the robot's logger would (see the module's documentation)."""

    def __init__(self, n, digits, reading, rng, truth):
        self.n, self.digits, self.reading, self.rng, self.truth = n, digits, reading, rng, truth
        self.lines, self.previous = [], None
        self.repeated, self.stalls, self.truths = 0, 0, []
        names = [f"{p}{i}" for p in ("q", "qd", "tau") for i in range(1, n + 1)]
        if truth:
            names += [f"{p}{i}" for p in ("tau_true", "q_true", "qd_true", "qdd_true") for i in range(1, n + 1)]
        self.header = ",".join(["t"] + names)

    def next_gap(self):
        """Substeps until the next row."""
        if self.rng.integers(STALL_EVERY) == 0:
            self.stalls += 1
            return int(self.rng.integers(STALL[0], STALL[1] + 1))
        return int(self.rng.integers(STEP_JITTER[0], STEP_JITTER[1] + 1))

    def row(self, t, sim):
        tau, q, qd, qdd = sim.state()
        state = [significant(v, self.digits) for v in q] + [significant(v, 6) for v in sim.velocity]
        if self.previous is not None and self.rng.integers(REPEAT_EVERY) == 0:
            state = self.previous
            self.repeated += 1
        self.previous = state
        values = [f"{t:.4f}"] + state + [significant(v, 6) for v in self.reading(tau)]
        if self.truth:
            values += [f"{v:.9g}" for v in np.concatenate([tau, q, qd, qdd])]
            self.truths.append((tau, q, qd, qdd))
        self.lines.append(",".join(values))

    def text(self):
        return self.header + "\n" + "\n".join(self.lines) + "\n"


def run(file_robot, simulated, drives, trajectory, seconds, logger):
    sim = DriveSimulation(file_robot, simulated, drives, trajectory)
    for _ in range(int(round(SETTLE_S / SUBSTEP))):
        sim.step()
    start, end = sim.steps, sim.steps + int(round(seconds / SUBSTEP))
    due = start
    while due < end:
        while sim.steps < due:
            sim.step()
        logger.row(sim.time() - SETTLE_S, sim)
        due += logger.next_gap()
    return logger


def check_with_pinocchio(simulated, drives, truths):
    """The drive law at every truth row by Pinocchio: rnea with the armature plus friction."""
    pin_robot = PinocchioRobot(simulated)
    pin_robot.model.armature = np.array([d[0] for d in drives])
    tau = np.array([t[0] for t in truths])
    scale = np.max(np.abs(tau), axis=0)
    worst = 0.0
    for tau_true, q, qd, qdd in truths:
        _, _, links = pin_robot.dynamics(q, qd, qdd)
        law = links + np.array([robot_file.friction_torque(d, v) for d, v in zip(drives, qd)])
        worst = max(worst, float(np.max(np.abs(law - tau_true) / scale)))
    if worst > 1e-9:
        raise SystemExit(f"the simulated drive torques miss Pinocchio's drive law by {worst:.1e} of scale")
    return worst


def drive_json(drives):
    keys = ("armature", "viscous", "coulomb", "offset", "smoothing")
    return [dict(zip(keys, (float(x) for x in drive))) for drive in drives]


def dataset(name, robot_path, file_robot, simulated, drives, training, held_out, digits, reading, noise, rng, out):
    n = file_robot.dof
    entry = {"robot_file": robot_path}
    for part, trajectory, seconds, truth in [("training", training, TRAINING_S, False),
                                             ("held_out", held_out, HELD_OUT_S, True)]:
        logger = run(file_robot, simulated, drives, trajectory, seconds,
                     Logger(n, digits, reading, rng, truth))
        if truth:
            worst = check_with_pinocchio(simulated, drives, logger.truths)
            print(f"{name}: the held-out truth agrees with Pinocchio's drive law to {worst:.1e} of scale")
        path = out / f"{name}_{part}.csv"
        path.write_text(logger.text())
        entry[part] = {"file": path.name, "rows": len(logger.lines), "seconds": seconds,
                       "repeated_rows": logger.repeated, "stalls": logger.stalls}
    entry.update({
        "simulated_robot": [{"mass": j.link.mass, "com": j.link.com.tolist(), "inertia": j.link.inertia.tolist()}
                            for j in simulated.joints],
        "drives": drive_json(drives),
        "torque_noise": [float(x) for x in noise],
        "position_digits": digits,
        "velocity_filter_time_constant_s": VELOCITY_FILTER_S,
    })
    return entry


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=pathlib.Path, default=OUT)
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    index = {"substep_s": SUBSTEP, "controller_hz": 1.0 / (CYCLE * SUBSTEP), "settle_s": SETTLE_S,
             "row_step_substeps": STEP_JITTER, "stall_substeps": STALL, "stall_every_rows": STALL_EVERY,
             "repeat_every_rows": REPEAT_EVERY, "friction_law": "viscous * qd + coulomb * tanh(qd / smoothing) + offset"}

    panda = robot_file.load(ROOT / "robots" / "franka_panda.yaml")
    simulated = perturbed(panda, np.random.default_rng(3301))
    drives = panda_drives(panda.dof, np.random.default_rng(3302))
    rng = np.random.default_rng(3303)
    noise = np.array(PANDA_NOISE)
    excitation = identification_data.excitation_trajectory(OUT / "panda_excitation.csv")
    index["panda"] = dataset("panda", "robots/franka_panda.yaml", panda, simulated, drives, excitation,
                             point_to_point(PANDA_POSES, PANDA_MOVE, PANDA_DWELL), 6,
                             lambda tau: tau + noise * rng.normal(size=tau.size), noise, rng, args.out)
    index["panda"]["excitation"] = "panda_excitation.csv"

    kuka = robot_file.load(ROOT / "robots" / "kuka_kr1000.yaml")
    simulated = perturbed(kuka, np.random.default_rng(3311))
    drives = kuka_drives(np.random.default_rng(3312))
    rng = np.random.default_rng(3313)
    per_amp = np.array(KUKA_TORQUE_CONSTANT) * np.array(KUKA_GEAR)  # joint N*m per A
    step = 2 * np.array(KUKA_PEAK_CURRENT) / 2**CONVERTER_BITS
    peak = np.array(KUKA_PEAK_CURRENT)

    def motor_reading(tau):
        current = tau / per_amp + KUKA_CURRENT_NOISE * rng.normal(size=tau.size)
        if np.any(np.abs(current) > peak):
            raise SystemExit(f"a current beyond the converter's range: {current} A")
        return np.round(current / step) * step * per_amp

    # The converter's rounding adds step^2 / 12 to the current's variance.
    noise = np.sqrt(KUKA_CURRENT_NOISE**2 + step**2 / 12) * per_amp
    excitation = identification_data.excitation_trajectory(identification_data.EXCITATION)
    index["kuka"] = dataset("kuka", "robots/kuka_kr1000.yaml", kuka, simulated, drives, excitation, cd.TRAJECTORIES["pick_and_place"][0],
                            5, motor_reading, noise, rng, args.out)
    index["kuka"]["excitation"] = "validation/identification/excitation.csv"
    index["kuka"]["motors"] = {"rotor_inertia_kg_m2": KUKA_ROTOR, "gear_ratio": KUKA_GEAR,
                               "torque_constant_nm_per_a": KUKA_TORQUE_CONSTANT,
                               "converter_range_a": KUKA_PEAK_CURRENT, "converter_bits": CONVERTER_BITS,
                               "current_noise_a": KUKA_CURRENT_NOISE,
                               "torque_step_nm": (step * per_amp).tolist()}
    (args.out / "index.json").write_text(json.dumps(index, indent=1) + "\n")
    for name in ("panda", "kuka"):
        e = index[name]
        print(f"{name}: {e['training']['rows']} rows trained, {e['held_out']['rows']} held out "
              f"({e['training']['repeated_rows'] + e['held_out']['repeated_rows']} repeated, "
              f"{e['training']['stalls'] + e['held_out']['stalls']} stalls) -> {args.out}")


if __name__ == "__main__":
    main()
