"""Simulated data for evaluating collision detection on robots/kuka_kr1000.yaml.

The logged qd_cmd, qdd_ff are what the controller hands the collision monitor: the commanded
velocity at the sample, and the acceleration that the feed-forward torque it holds for the next
step gives the robot at the measured position and commanded velocity, by its own model
(M(q)^-1 (tau_ff - h(q, qd_cmd))). Not the desired acceleration itself: the feed-forward is
computed for the desired state at mid-step, half a step away from the measured one, and the
difference in gravity and inertia over that half step (up to 13 N*m at the base on these
trajectories) is not a contact. The contact and the servo's response to it (the PD part of
the torque) are in neither quantity.

Two sensors are logged. fx..tz: the wrench at the row's instant under the torque the
controller applies from there on (an ideal sensor that reads at the torque step's instant, the
feed-forward acceleration's). fx_mean..tz_mean: the sensor's mean over the 1 ms step ending at
the row (what a real sensor that averages over its sample period reads; Simpson's rule over the
step's start, its middle (a copy of the state advanced by dt/2) and its end, under the torque
and contact held over it). A real sensor's latency is applied by the Rust evaluation
(`case-study/src/measurement.rs`), as the rest of the measurement model is.

Physics only: the measurement model (sensor noise, bias drift, quantisation, encoder
quantisation) is applied by the Rust evaluation from a seed, so one dataset serves every
noise setting. MuJoCo integrates the robot (RK4, 1 ms; computed-torque feed-forward evaluated at the middle
of each 1 ms hold, plus PD) along production-like trajectories:

  pick_and_place  joints 1-6 move between four poses with quintic point-to-point profiles,
                  0.3 s dwells, about 1.2 s a move;
  palletising     long joint 1 swings (120 deg) with the arm reaching in and out;
  seam_following  slow, continuous motion of every joint (sums of sines), as in welding.

Contacts (known force, at a known point on the capsule of one of links 2-6, pushing into the
surface within 30 deg of its normal, drawn again until the point is on the outer surface at
that pose and a pusher can reach it) are applied as external forces on the link body:
  ramp    rises linearly to its peak in 50 ms, holds 150 ms, falls in 50 ms (a firm push);
  impact  a 20 ms half-sine.
Peaks: 25, 50, 100, 200, 500 N. Each trial is a window of 0.5 s at 1 kHz starting at a random
time of a random trajectory, with the onset at 0.2 s; the robot runs contact-free from the
trajectory's start to the window, so the state at onset is that of normal operation.
Collision-free: each trajectory's second cycle without contact (the first holds the start's
transient).
Identification: 20 s of contact-free excitation of every joint (sums of sines), for
identifying the inertial parameters; kept apart from the contact-free cycles above.

Model mismatch (--mismatch): the simulated robot's link masses are off by up to 2 % and its
centres of mass by up to 10 mm (uniform, seeded) from the file's, while the controller's
feed-forward and the monitor keep the file's model.

Drives (--drives, for a joint-side monitor such as a generalised-momentum observer): the same
trajectories and contacts (the same draws), the simulated robot's joints with friction
    tau_friction_i = -(fv_i qd_i + fc_i tanh(qd_i / 0.01 rad/s))
(held over each step at the state it starts from, like the drive torque), and the controller
adding the same friction's compensation at its desired velocity, fv_i qdr_i + fc_i
tanh(qdr_i / 0.01 rad/s), to its feed-forward torque (not to what qdd_ff is computed from, so
qdd_ff means what it means without --drives, and the tracking is that of the frictionless
robot). fv_i x 1 rad/s is 1 % and fc_i 1.5 % of joint i's peak |drive torque| over the
contact-free cycles without --drives (41362, 4917, 4046, 3529, 432, 6.58 N*m), rounded to two
significant figures: fv = (410, 49, 40, 35, 4.3, 0.066) N*m*s/rad, fc = (620, 74, 61, 53, 6.5,
0.099) N*m. Two more groups of columns: qd1..qd6, the simulated robot's joint velocity at the
sample, and tau1..tau6, the torque the drives apply from the sample over the next step
(feed-forward, friction compensation and PD; the friction itself not included); then
q1_fine..q6_fine, what float32 rounds off each q (up to 1.2e-7 rad, coarser than a motor
encoder behind its gear resolves: q + q_fine is the position to 1e-14 rad). index.json
also holds "drives": true, "friction" (the parameters) and "peak_drive_torque_nm" (per joint,
max |tau| over this run's contact-free cycles, compensation included: within 3 % of the
figures above). On those cycles the friction reaches 2-6 % of the peak drive torque (1.4 kN*m
at joint 1), the tracking and the base wrench stay within 1e-5 deg and 0.04 N, N*m of the
frictionless run's, and tau + tau_friction(qd) = M(q) qdd + h(q, qd) to the float32 rounding
of qd (1.3 N*m at joint 1, 3e-5 of its peak, by differences of the logged qd).

Output (validation/collision/, --mismatch in mismatch/, --drives in drives/): *.f32z (float32
rows, compressed losslessly: `f32z.py`) and index.json describing columns, trials and contacts.

    python collision_data.py [--mismatch | --drives] [--trials-per-case N] [--seed S] [--out DIR]
"""

import argparse
import copy
import json
import math
import pathlib

import mujoco
import numpy as np

import f32z
import robot_file
from engines import MujocoRobot

ROOT = pathlib.Path(__file__).resolve().parent.parent
DT = 0.001
DEG = math.pi / 180
FORCES = [25.0, 50.0, 100.0, 200.0, 500.0]
SERVO_RAD_S = 60.0
PROFILES = ["ramp", "impact"]
WINDOW = 0.5
ONSET = 0.2
COLUMNS = ["t"] + [f"q{i}" for i in range(1, 7)] + [f"qd_cmd{i}" for i in range(1, 7)] + \
    [f"qdd_ff{i}" for i in range(1, 7)] + ["fx", "fy", "fz", "tx", "ty", "tz", "contact_n"] + \
    ["fx_mean", "fy_mean", "fz_mean", "tx_mean", "ty_mean", "tz_mean"]
DRIVE_COLUMNS = [f"qd{i}" for i in range(1, 7)] + [f"tau{i}" for i in range(1, 7)] + [f"q{i}_fine" for i in range(1, 7)]
# --drives: joint friction, from the peak drive torques of the contact-free cycles without it
# (see the module's documentation).
VISCOUS = [410.0, 49.0, 40.0, 35.0, 4.3, 0.066]  # N*m*s/rad
COULOMB = [620.0, 74.0, 61.0, 53.0, 6.5, 0.099]  # N*m
SMOOTH = 0.01  # rad/s


def quintic(q0, q1, duration, t):
    s = min(max(t / duration, 0.0), 1.0)
    p = 10 * s**3 - 15 * s**4 + 6 * s**5
    v = (30 * s**2 - 60 * s**3 + 30 * s**4) / duration
    a = (60 * s - 180 * s**2 + 120 * s**3) / duration**2
    d = q1 - q0
    return q0 + d * p, d * v, d * a


def point_to_point(poses, move, dwell):
    """Cyclic joint-space moves between poses with rests between them."""
    poses = [np.array(p) * DEG for p in poses]
    period = len(poses) * (move + dwell)

    def at(t):
        t = t % period
        k = int(t // (move + dwell))
        local = t - k * (move + dwell)
        q0, q1 = poses[k], poses[(k + 1) % len(poses)]
        if local < dwell:
            return q0.copy(), np.zeros(6), np.zeros(6)
        return quintic(q0, q1, move, local - dwell)

    return at, period


def seam(t):
    w = np.array([0.21, 0.17, 0.13, 0.37, 0.29, 0.41]) * 2 * math.pi
    a = np.array([25, 10, 12, 40, 30, 60]) * DEG
    c = np.array([0, -15, 20, 0, 30, 0]) * DEG
    return c + a * np.sin(w * t), a * w * np.cos(w * t), -a * w * w * np.sin(w * t)


def excitation(t):
    """Every joint through much of its range at once, at the speeds and accelerations of the
    production cycles (joint 1 up to 2 rad/s and 3.6 rad/s^2), for identifying the inertial
    parameters (periods 1.9 to 3.4 s, none shared with the production cycles)."""
    w = np.array([0.29, 0.37, 0.33, 0.45, 0.41, 0.53]) * 2 * math.pi
    a = np.array([60, 20, 25, 60, 45, 90]) * DEG
    c = np.array([0, -15, 20, 0, 30, 0]) * DEG
    return c + a * np.sin(w * t), a * w * np.cos(w * t), -a * w * w * np.sin(w * t)


IDENTIFICATION_SECONDS = 20.0

TRAJECTORIES = {
    "pick_and_place": point_to_point([[0, -20, 30, 0, 30, 0], [45, -10, 10, 30, 60, 90], [80, -30, 40, -20, 20, 180],
                                      [30, 0, 0, 10, 45, 45]], move=1.2, dwell=0.3),
    "palletising": point_to_point([[-60, -10, 20, 0, 40, 0], [60, -30, 45, 0, 20, 90], [-60, 5, -5, 0, 60, 180],
                                   [60, -20, 30, 0, 30, 270]], move=2.0, dwell=0.5),
    "seam_following": (seam, 20.0),
}


def perturbed(robot, rng):
    """A copy with masses off by up to 2 % and centres of mass by up to 10 mm."""
    robot = copy.deepcopy(robot)
    for joint in robot.joints:
        link = joint.link
        link.mass *= 1.0 + rng.uniform(-0.02, 0.02)
        offset = rng.normal(size=3)
        link.com = link.com + offset / np.linalg.norm(offset) * rng.uniform(0.0, 0.010)
    return robot


class Friction:
    """Viscous plus smoothed Coulomb friction in every joint."""

    def __init__(self, viscous=VISCOUS, coulomb=COULOMB, smooth=SMOOTH):
        self.viscous, self.coulomb, self.smooth = np.array(viscous), np.array(coulomb), smooth

    def __call__(self, qd):
        """The torque the friction exerts on the joints moving at qd (opposing the motion)."""
        return -(self.viscous * qd + self.coulomb * np.tanh(qd / self.smooth))

    def described(self):
        return {"viscous_nm_s_per_rad": self.viscous.tolist(), "coulomb_nm": self.coulomb.tolist(),
                "smooth_rad_s": self.smooth}


class Simulation:
    def __init__(self, robot, trajectory, simulated=None, payload=None, friction=None):
        self.robot = robot
        self.trajectory = trajectory
        # With a `Friction`, the simulated joints have it, the controller compensates it at its
        # desired velocity, and the rows end with the joint velocity and the drive torque.
        self.friction = friction
        # The simulated robot may differ from the model the controller uses, and may carry a
        # payload (a `robot_file.Body` in {N}; carrying_data.py varies it with `vary`).
        self.sim = MujocoRobot(simulated or robot, payload)
        self.planner = MujocoRobot(robot)
        m, d = self.sim.model, self.sim.data
        m.opt.timestep = DT
        m.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
        # Start on the trajectory, moving as it moves (the seam never rests).
        q0, qd0, _ = trajectory(0.0)
        d.qpos[:] = q0
        d.qvel[:] = qd0
        mujoco.mj_forward(m, d)
        full = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, full)
        inertia = np.diag(full).copy()
        # Position loops of about 10 Hz bandwidth, critically damped, as industrial drives have.
        self.kp = inertia * SERVO_RAD_S**2
        self.kd = inertia * 2 * SERVO_RAD_S
        self.bodies = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, j.name) for j in robot.joints]
        self.last_control = (None, None)

    def control_key(self):
        """What `control` depends on: the time and the measured state (the planner is stateless)."""
        d = self.sim.data
        return d.time, d.qpos.tobytes(), d.qvel.tobytes()

    def control(self):
        """`step` asks twice at each instant, after the step to it and before the step from it:
        the second time, the first answer is handed back (the same bits, computed once)."""
        key = self.control_key()
        if key != self.last_control[0]:
            answer = self.new_control()
            for array in answer:
                array.setflags(write=False)  # handed out twice: nobody may change it
            self.last_control = key, answer
        return self.last_control[1]

    def new_control(self):
        """Torque for the next step: feed-forward of the desired motion at the middle of the
        step it is held for (so holding it costs an error of order dt^2, not dt), plus PD on
        the tracking error now; with friction, plus its compensation at the commanded velocity.
        Also returns what the controller hands the monitor: the commanded velocity now and the
        acceleration the (rigid-body) feed-forward gives at the measured position (see the
        module's documentation)."""
        d = self.sim.data
        qr, qdr, _ = self.trajectory(d.time)
        middle = self.trajectory(d.time + DT / 2)
        _, _, ff = self.planner.dynamics(*middle)
        drive = ff if self.friction is None else ff - self.friction(qdr)
        return self.torque(drive, qr - d.qpos, qdr - d.qvel), qdr, self.planner.forward(d.qpos, qdr, ff)

    def snapshot(self):
        """A copy of the simulated robot's whole state (MuJoCo's data)."""
        return copy.copy(self.sim.data)

    def resume(self, snapshot):
        """Continue from a `snapshot` of a simulation built with the same arguments: every later
        step gives the same bits as that simulation's would have. The snapshot holds MuJoCo's
        data, not its model: not for simulations that change the model as they run (as
        carrying_data.py's `Carrying` does)."""
        mujoco.mj_copyData(self.sim.data, self.sim.model, snapshot)

    def torque(self, ff, error, rate):
        """Feed-forward plus PD: a position loop per joint."""
        return ff + self.kp * error + self.kd * rate

    def vary(self, t):
        """What changes with time besides the trajectory, set for time t: called with the
        middle of each step before the step, and with the new time before the logged instant.
        Nothing here (carrying_data.py: the payload and the controller's model of it)."""

    def applied(self, tau):
        """The generalised force on the joints under the drive torque tau: with friction, at the
        joint velocity now (held over the step, as tau is)."""
        return tau if self.friction is None else tau + self.friction(self.sim.data.qvel)

    def wrench_now(self):
        """What the robot exerts on the sensor now, under the applied forces as they are set."""
        m, d = self.sim.model, self.sim.data
        mujoco.mj_forward(m, d)
        force, torque = self.sim.sensor_reading()
        return -np.concatenate([force, torque])

    def wrench_at_middle(self):
        """The same half a step on (a copy of the state advanced by RK4 over dt/2 under the
        forces set for the step); the simulation itself does not move."""
        m, d = self.sim.model, self.sim.data
        if getattr(self, "scratch", None) is None:
            self.scratch = mujoco.MjData(m)
        half = self.scratch
        mujoco.mj_copyData(half, m, d)
        m.opt.timestep = DT / 2
        try:
            mujoco.mj_step(m, half)
        finally:
            m.opt.timestep = DT
        mujoco.mj_forward(m, half)
        return -half.sensordata[0:6].copy()

    def step(self, contact=None):
        """One 1 ms step; contact = (link index, point in the link frame, force in the link
        frame) held over the step. Returns the row logged at the new time (with friction,
        followed by the joint velocity and the drive torque from the new time on)."""
        m, d = self.sim.model, self.sim.data
        d.xfrc_applied[:] = 0
        if contact is not None:
            link, point, force = contact
            body = self.bodies[link]
            rotation = d.xmat[body].reshape(3, 3)
            world_point = d.xpos[body] + rotation @ point
            world_force = rotation @ force
            d.xfrc_applied[body, :3] = world_force
            d.xfrc_applied[body, 3:] = np.cross(world_point - d.xipos[body], world_force)
        self.vary(d.time + DT / 2)
        tau, _, _ = self.control()
        d.qfrc_applied[:] = self.applied(tau)
        start, middle = self.wrench_now(), self.wrench_at_middle()
        mujoco.mj_step(m, d)
        # The step's end under what acted over it (the torque and the contact held), before the
        # controller's next torque: with its start and middle, the sensor's mean over the step
        # by Simpson's rule (the wrench is smooth within a step; off by dt^4/2880 times its
        # fourth derivative).
        end = self.wrench_now()
        mean = (start + 4.0 * middle + end) / 6.0
        # The sensor at the new instant, under the torque the controller applies there.
        self.vary(d.time)
        tau, qdr, qdd_ff = self.control()
        d.qfrc_applied[:] = self.applied(tau)
        mujoco.mj_forward(m, d)
        force, torque = self.sim.sensor_reading()
        magnitude = float(np.linalg.norm(force_on(contact))) if contact is not None else 0.0
        row = [d.time, *d.qpos, *qdr, *qdd_ff, *(-force), *(-torque), magnitude, *mean]
        if self.friction is None:
            return row
        # What float32 rounds off q (up to 1.2e-7 rad, coarser than a motor encoder's step):
        # q1..6 + q1_fine..q6_fine is q to 1e-14 rad.
        fine = d.qpos - d.qpos.astype(np.float32).astype(np.float64)
        return row + [*d.qvel, *tau, *fine]


def run_cycles(sim, period, starts):
    """Two cycles from the trajectory's start; returns the second one's rows and snapshots of
    the state after each step count in `starts` (run further if one is later). The trials'
    lead-ins are the same contact-free run from the start, so one run serves them all: a trial
    resumes its snapshot instead of simulating its lead-in again."""
    cycle = int(round(period / DT))
    wanted = set(starts)
    steps = max([2 * cycle, *wanted])
    snapshots, rows = {}, []
    for k in range(steps + 1):
        if k in wanted:
            snapshots[k] = sim.snapshot()
        if k == steps:
            break
        row = sim.step()
        if cycle <= k < 2 * cycle:
            rows.append(row)
    return rows, snapshots


def draw_trials(rng, forces, trials_per_case):
    """(peak, profile, trajectory, start s) of each trial, drawn in this order."""
    names = list(TRAJECTORIES)
    return [(peak, kind, names[int(rng.integers(len(names)))], float(rng.uniform(2.0, 12.0)))
            for peak in forces for kind in PROFILES for _ in range(trials_per_case)]


def lead_steps(start):
    return int(round(start / DT))


def run_trials(make_simulation, robot, trials, snapshots, rng, index):
    """Each trial resumes its trajectory's snapshot at its start, runs to the onset, draws a
    contact a pusher can reach at that pose and applies it over the rest of the window.
    Appends each trial's entry to index["trials"]; returns all rows."""
    all_rows = []
    for peak, kind, name, start in trials:
        sim = make_simulation(TRAJECTORIES[name][0])
        sim.resume(snapshots[name][lead_steps(start)])
        rows = [sim.step() for _ in range(int(round(ONSET / DT)))]
        link, point, direction, t0 = push(sim, robot, rng, kind, peak, WINDOW - ONSET, rows)
        all_rows.extend(rows)
        index["trials"].append({"peak_n": peak, "profile": kind, "trajectory": name, "start_s": start,
                                "onset_s": t0, "link": link + 1, "point_link_frame": point.tolist(),
                                "direction_link_frame": direction.tolist(), "rows": len(rows)})
    return all_rows


def push(sim, robot, rng, kind, peak, seconds, rows):
    """From the pose now: draws a contact a pusher can reach (up to 200 draws) and applies it
    with the profile for `seconds`, appending the steps' rows. Returns (link, point,
    direction, onset time)."""
    for _ in range(200):
        link, point, direction = random_contact(robot, rng)
        if reachable(sim, robot, link, point, direction):
            break
    t0 = sim.sim.data.time
    for _ in range(int(round(seconds / DT))):
        magnitude = profile(kind, peak, sim.sim.data.time - t0)
        rows.append(sim.step((link, point, direction * magnitude) if magnitude > 0 else None))
    return link, point, direction, t0


def force_on(contact):
    return contact[2]


def profile(kind, peak, t):
    if kind == "ramp":
        if t < 0:
            return 0.0
        if t < 0.05:
            return peak * t / 0.05
        if t < 0.2:
            return peak
        return peak * max(0.0, 1 - (t - 0.2) / 0.05)
    return peak * math.sin(math.pi * t / 0.02) if 0 <= t < 0.02 else 0.0


def capsules_in_world(sim, robot):
    d = sim.sim.data
    out = []
    for joint, body in zip(robot.joints, sim.bodies):
        c = joint.capsule
        r, o = d.xmat[body].reshape(3, 3), d.xpos[body]
        out.append((o + r @ c["from"], o + r @ c["to"], c["radius"]))
    return out


def reachable(sim, robot, link, point, direction):
    """The contact point is on the robot's outer surface at this pose and a pusher can come in
    along the force: neither the point nor 3 m of its approach line is inside another link."""
    d = sim.sim.data
    body = sim.bodies[link]
    r = d.xmat[body].reshape(3, 3)
    p, u = d.xpos[body] + r @ point, r @ direction
    others = [c for i, c in enumerate(capsules_in_world(sim, robot)) if i != link]
    for s in np.arange(0.0, 3.0, 0.005):
        x = p - u * s
        for a, b, radius in others:
            t = np.clip((x - a) @ (b - a) / ((b - a) @ (b - a)), 0.0, 1.0)
            if np.linalg.norm(x - (a + t * (b - a))) <= radius:
                return False
    return True


def random_contact(robot, rng):
    """A point on the capsule of one of links 2-6 and an inward push within 30 deg of the
    normal, in that link's frame (joint frame = link frame for modified D-H)."""
    link = int(rng.integers(1, 6))
    capsule = robot.joints[link].capsule
    a, b, r = capsule["from"], capsule["to"], capsule["radius"]
    axis = b - a
    t = rng.uniform(0.1, 0.9)
    helper = np.array([1.0, 0, 0]) if abs(axis[0]) < 0.9 * np.linalg.norm(axis) else np.array([0, 1.0, 0])
    e1 = np.cross(axis, helper)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(axis / np.linalg.norm(axis), e1)
    phi = rng.uniform(0, 2 * math.pi)
    normal = math.cos(phi) * e1 + math.sin(phi) * e2
    point = a + t * axis + r * normal
    # A direction within 30 deg of -normal.
    tilt = rng.uniform(0, 30 * DEG)
    spin = rng.uniform(0, 2 * math.pi)
    tangent = math.cos(spin) * np.cross(normal, e1 if abs(normal @ e1) < 0.9 else e2)
    tangent /= max(np.linalg.norm(tangent), 1e-12)
    direction = -math.cos(tilt) * normal + math.sin(tilt) * tangent
    return link, point, direction / np.linalg.norm(direction)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--trials-per-case", type=int, default=16)
    mode = parser.add_mutually_exclusive_group()
    mode.add_argument("--mismatch", action="store_true", help="simulate a robot that differs from the model")
    mode.add_argument("--drives", action="store_true", help="joint friction; log joint velocities and drive torques")
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument("--out", type=pathlib.Path, default=ROOT / "validation" / "collision")
    args = parser.parse_args()
    robot = robot_file.load(ROOT / "robots" / "kuka_kr1000.yaml")
    rng = np.random.default_rng(args.seed)
    simulated = perturbed(robot, np.random.default_rng(args.seed + 1000)) if args.mismatch else None
    friction = Friction() if args.drives else None
    if args.out == ROOT / "validation" / "collision" and (args.mismatch or args.drives):
        args.out = args.out / ("mismatch" if args.mismatch else "drives")
    args.out.mkdir(parents=True, exist_ok=True)
    columns = COLUMNS + DRIVE_COLUMNS if args.drives else COLUMNS
    index = {"mismatch": bool(args.mismatch), "columns": columns, "dt": DT, "window_s": WINDOW, "onset_s": ONSET, "free": [], "trials": []}
    if args.drives:
        index.update({"drives": True, "friction": friction.described()})
    peak_drive = np.zeros(robot.dof)

    # The trials are drawn first (the contact-free runs draw nothing from rng): their starts
    # say where the contact-free runs keep snapshots.
    trials = draw_trials(rng, FORCES, args.trials_per_case)
    snapshots = {}
    for name, (trajectory, period) in TRAJECTORIES.items():
        sim = Simulation(robot, trajectory, simulated, friction=friction)
        # The second cycle: the first starts with the controller's transient (with mismatch,
        # the start state is not the simulated robot's steady tracking state), and the
        # evaluation replays cycles back to back.
        starts = [lead_steps(start) for _, _, trial, start in trials if trial == name]
        rows, snapshots[name] = run_cycles(sim, period, starts)
        if args.drives:
            tau = slice(len(COLUMNS) + robot.dof, len(COLUMNS) + 2 * robot.dof)
            peak_drive = np.maximum(peak_drive, np.max(np.abs(np.array(rows)[:, tau]), axis=0))
        f32z.write(args.out / f"free_{name}.f32z", rows)
        index["free"].append({"trajectory": name, "file": f"free_{name}.f32z", "rows": len(rows), "seconds": period})

    if args.drives:
        index["peak_drive_torque_nm"] = peak_drive.tolist()

    # Contact-free, for identifying the model (not part of the evaluation's contact-free hour).
    sim = Simulation(robot, excitation, simulated, friction=friction)
    for _ in range(int(round(1.0 / DT))):
        sim.step()
    rows = [sim.step() for _ in range(int(round(IDENTIFICATION_SECONDS / DT)))]
    f32z.write(args.out / "identification.f32z", rows)
    index["identification"] = {"file": "identification.f32z", "rows": len(rows), "seconds": IDENTIFICATION_SECONDS}

    all_rows = run_trials(lambda trajectory: Simulation(robot, trajectory, simulated, friction=friction),
                          robot, trials, snapshots, rng, index)
    f32z.write(args.out / "trials.f32z", all_rows)
    index["trials_file"] = "trials.f32z"
    (args.out / "index.json").write_text(json.dumps(index, indent=1) + "\n")
    print(f"{len(trials)} contact trials, {len(index['free'])} contact-free cycles -> {args.out}")
    if args.drives:
        print(f"peak drive torques (contact-free cycles): {', '.join(f'{x:.1f}' for x in peak_drive)} N*m")


if __name__ == "__main__":
    main()
