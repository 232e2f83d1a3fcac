"""Simulated data for evaluating payload estimation and collision detection while the KUKA
(robots/kuka_kr1000.yaml) carries loads of 100 to 1000 kg.

Physics only, as collision_data.py (whose simulation this reuses: `Simulation`, `push` (a
contact drawn where a pusher can reach it, then applied), the logged columns): MuJoCo, RK4 at 1 ms, computed-torque
feed-forward at the middle of each 1 ms hold plus PD; the measurement model is the Rust
evaluation's. The logged qd_cmd, qdd_ff are what the controller hands the monitor (see
collision_data.py): the commanded velocity, and the acceleration its feed-forward gives by its
own model at the measured position.

The cycle (pick and place, modified D-H joint angles, quintic moves, the poses and speeds of
collision_data.py's pick_and_place):

  t = 0     at rest at A = (0, -20, 30, 0, 30, 0) deg (the evaluation tares here)
  t = 0.3   grasp; the part leaves the table while the robot dwells at A until 0.9
  0.9-2.4   A -> B = (45, -10, 10, 30, 60, 90),  dwell 0.3
  2.7-4.2   B -> C = (80, -30, 40, -20, 20, 180), dwell 0.3
  4.5-6.0   C -> E = (30, 0, 0, 10, 45, 45)
  t = 6.0   release, at the start of a 0.6 s dwell at E
  6.6-8.6   E -> A (2 s); the cycle lasts 8.6 s

The wrist turns up to 135 deg in 1.5 s (joint 6 up to 3.0 rad/s and 6 rad/s^2, within
pick_and_place's 3.7 rad/s and 9.4 rad/s^2), so the load's inertia shows in the base wrench,
not only its weight.

The load: a homogeneous steel box (7850 kg/m^3) of mass uniform in 100..1000 kg, side ratios
uniform in 0.5..2, turned by a uniformly random rotation (products of inertia nonzero), its
centre of mass in {N} in a random direction at uniform 0..0.3 m from the flange's origin. The
simulated robot carries it as a body fixed to the last link (engines.py's payload) whose
inertial parameters (mass, inertia, both scaled by the share; centre of mass and principal axes
fixed) are set in the MuJoCo model at run time: the share hanging on the flange ramps linearly
from 0 to 1 in 0.3 s from the grasp (the part leaving the table) and back to 0 in 0.3 s from
the release. Checked before the run: at rest, the simulated sensor's force is
(robot + share x load) g and its whole wrench that of a model compiled with the scaled load.

The controller: the robot file's model plus a nominal payload, the load as the integrator
entered it: mass x (1 + U(-5 %, 5 %)), centre of mass off by a random offset of up to 20 mm,
inertia scaled by the mass ratio. Its feed-forward (collision_data.py's `Simulation.control`:
the desired motion at the middle of each 1 ms hold) and qdd_ff use no payload before the grasp
event, the nominal from it, none again from the release event. The PD part is 10 Hz, critically
damped, in joint accelerations through the controller's mass matrix at the measured position
(M (w^2 e + 2 w e'), w = 60 rad/s), that matrix carrying as much of the nominal load as the lift
has put on the flange (the controller knows when it lifts and for how long). Not
collision_data.py's independent joint loops (gains from the diagonal of M at the start): with a
load of up to 1000 kg the wrist's mass matrix is far from diagonal, and such loops are
unstable at 1 ms with the heaviest loads (made safe by lower gains, they track several times
worse), and fixed for the bare robot they leave joint 6 (0.6 kg m^2 of its own, up to about
200 with the load) 20 deg behind. Tracking while carrying: within 0.05 deg, the base wrench
within 7 N and 12 N*m of the model's with the true load at the logged (q, qd_cmd, qdd_ff).
At the grasp the feed-forward holds the whole nominal load while the part is still leaving the
table (and drops it at the release while it is still on the flange): the wrist deflects by up
to 1.2 deg and the base wrench departs from the model by up to 4 kN (7 kN at the release) over
those 0.3 s, back within a few N 0.5 s after the event (the monitor's settling time).

Data (validation/collision/carrying/):
  cycles.f32z   12 contact-free cycles, each with its own load, simulated from rest at A,
                back to back (8600 rows each, t = 0.001 .. 8.6 s; t restarts in each);
  trials.f32z   contacts while carrying: for each peak (100, 200, 500 N) and profile (ramp,
                impact, as collision_data.py), 24 trials, each with its own load; onset
                uniform in [3.2, 6.0] s of the cycle (after the payload estimate is adopted,
                still carrying), the contact point and direction drawn as collision_data.py
                does at the pose at onset; rows from t = 0.001 (rest at A) to onset + 0.3 s.
Columns: collision_data.py's COLUMNS (t, q1..6, qd_cmd1..6, qdd_ff1..6, fx..tz the clean
sensor wrench, contact_n) and load_share (0..1, the share of the load on the flange at the row).

index.json: {"columns", "dt", "cycles": [...], "trials": [...]}, entries in file order, each
  {"rows", "load": {"true": L, "nominal": L}, "events": [{"t", "kind": "grasp" | "release"}]}
  with L = {"mass" kg, "com" [3] m in {N}, "inertia" [xx, yy, zz, xy, xz, yz] kg m^2 about the
  centre of mass, axes of {N}}; trials also "peak_n", "profile", "onset_s", "link" (1-based),
  "point_link_frame", "direction_link_frame" (as collision_data.py's index). A trial's events
  are the cycle's up to its last row.

    python carrying_data.py [--seed S] [--out DIR]
"""

import argparse
import json
import pathlib
import time

import mujoco
import numpy as np

import f32z
import robot_file
from collision_data import COLUMNS, DEG, DT, PROFILES, SERVO_RAD_S, Simulation, push, quintic
from engines import MujocoRobot, PinocchioRobot, quaternion
from make_fixtures import random_rotation
from robot_file import Body

ROOT = pathlib.Path(__file__).resolve().parent.parent
STEEL = 7850.0  # kg/m^3
LIFT = 0.3  # s: the part leaving the table at a grasp, the fixture taking it at a release
POSES = {
    "A": [0, -20, 30, 0, 30, 0],
    "B": [45, -10, 10, 30, 60, 90],
    "C": [80, -30, 40, -20, 20, 180],
    "E": [30, 0, 0, 10, 45, 45],
}
# (seconds, the pose it ends at): a dwell keeps the pose, a move is quintic.
CYCLE = [(0.9, "A"), (1.5, "B"), (0.3, "B"), (1.5, "C"), (0.3, "C"), (1.5, "E"), (0.6, "E"), (2.0, "A")]
CYCLE_S = round(sum(s for s, _ in CYCLE), 9)  # 8.6
EVENTS = [{"t": 0.3, "kind": "grasp"}, {"t": round(sum(s for s, _ in CYCLE[:6]), 9), "kind": "release"}]  # 6.0
CYCLES = 12
FORCES = [100.0, 200.0, 500.0]
TRIALS_PER_CASE = 24
ONSETS = (3.2, 6.0)
AFTER_ONSET = 0.3
TARE = 0.3  # s at rest before the grasp


def cycle(t):
    """Desired position, velocity and acceleration at t (at rest at A after the end)."""
    start, here = 0.0, np.array(POSES["A"]) * DEG
    for seconds, name in CYCLE:
        there = np.array(POSES[name]) * DEG
        if t < start + seconds:
            return quintic(here, there, seconds, t - start)
        start, here = start + seconds, there
    return here.copy(), np.zeros(6), np.zeros(6)


def random_load(rng):
    """A steel box of 100..1000 kg, its centre of mass up to 0.3 m from the flange's origin."""
    mass = rng.uniform(100.0, 1000.0)
    direction = rng.normal(size=3)
    com = direction / np.linalg.norm(direction) * rng.uniform(0.0, 0.3)
    ratios = rng.uniform(0.5, 2.0, 2)
    a = (mass / STEEL / (ratios[0] * ratios[1])) ** (1 / 3)
    b, c = a * ratios
    rotation = random_rotation(rng)
    box = mass / 12 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b])
    inertia = rotation @ box @ rotation.T
    return Body(mass, com, (inertia + inertia.T) / 2)


def nominal_load(load, rng):
    """The load as the integrator entered it: mass 5 % off at most, centre of mass 20 mm."""
    ratio = 1.0 + rng.uniform(-0.05, 0.05)
    direction = rng.normal(size=3)
    com = load.com + direction / np.linalg.norm(direction) * rng.uniform(0.0, 0.020)
    return Body(load.mass * ratio, com, load.inertia * ratio)


def described(body):
    i = body.inertia
    return {"mass": body.mass, "com": body.com.tolist(),
            "inertia": [i[0, 0], i[1, 1], i[2, 2], i[0, 1], i[0, 2], i[1, 2]]}


def scaled(body, s):
    return Body(s * body.mass, body.com.copy(), s * body.inertia)


def share_at(t, events):
    """How much of the load hangs on the flange at t."""
    s = 0.0
    for e in events:
        x = min(max(round((t - e["t"]) / LIFT, 12), 0.0), 1.0)  # exactly 0 and 1 at the ends
        s = x if e["kind"] == "grasp" else s * (1.0 - x)
    return s


def mass_times(robot, q, v):
    """M(q) v by robot's model."""
    m, d = robot.model, robot.data
    d.qpos[:] = q
    mujoco.mj_kinematics(m, d)
    mujoco.mj_comPos(m, d)
    mujoco.mj_crb(m, d)
    out = np.zeros(m.nv)
    mujoco.mj_mulM(m, d, out, v)
    return out


class Carrying(Simulation):
    """collision_data.py's simulation along the cycle, the flange carrying share(t) of the load
    and the controller its nominal payload between the grasp and the release."""

    def __init__(self, robot, load, nominal, events=EVENTS):
        super().__init__(robot, cycle, payload=load)
        m = self.sim.model
        self.load, self.events = load, events
        self.body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "payload")
        # Compiled with the whole load; the inertial frame is never the body's own.
        m.body_sameframe[self.body] = mujoco.mjtSameFrame.mjSAMEFRAME_NONE
        moments, axes = np.linalg.eigh(load.inertia)
        if np.linalg.det(axes) < 0:
            axes[:, 2] *= -1
        self.moments, self.axes = moments, quaternion(axes)
        self.bare, self.carrying = self.planner, MujocoRobot(robot, nominal)
        self.share = None
        self.set_share(0.0)

    def control_key(self):
        """The answer also changes when the share or the nominal changed between the asks."""
        return (*super().control_key(), id(self.planner), self.share)

    def set_share(self, s):
        if s == self.share:
            return
        m = self.sim.model
        m.body_mass[self.body] = s * self.load.mass
        m.body_ipos[self.body] = self.load.com
        m.body_inertia[self.body] = s * self.moments
        m.body_iquat[self.body] = self.axes
        # Subtree masses: MuJoCo's reference point for the composite inertias.
        sub = m.body_mass.copy()
        for b in range(m.nbody - 1, 0, -1):
            sub[m.body_parentid[b]] += sub[b]
        m.body_subtreemass[:] = sub
        self.share = s

    def torque(self, ff, error, rate):
        """Feed-forward plus PD in joint accelerations, 10 Hz critically damped, through the
        controller's mass matrix at the measured position with the share of the nominal load
        the lift has put on the flange."""
        q = self.sim.data.qpos
        wanted = SERVO_RAD_S**2 * error + 2 * SERVO_RAD_S * rate
        if self.share == 0.0:
            return ff + mass_times(self.bare, q, wanted)
        if self.share == 1.0:
            return ff + mass_times(self.carrying, q, wanted)
        bare = mass_times(self.bare, q, wanted)
        return ff + bare + self.share * (mass_times(self.carrying, q, wanted) - bare)

    def holding(self, t):
        """The controller's nominal payload at t: on from the grasp event, off from the release."""
        held = False
        for e in self.events:
            if t >= e["t"] - DT / 4:
                held = e["kind"] == "grasp"
        return held

    def vary(self, t):
        self.set_share(share_at(t, self.events))
        self.planner = self.carrying if self.holding(t) else self.bare

    def step(self, contact=None):
        return super().step(contact) + [self.share]

    def finished(self, rows):
        """The rows, once sure that MuJoCo never reset a diverging simulation on the way (it
        carries on from the start, counting a warning)."""
        if any(w.number for w in self.sim.data.warning):
            raise RuntimeError(f"MuJoCo warned during the simulation: {[w.number for w in self.sim.data.warning]}")
        return rows


def check_statics(robot, load, nominal):
    """The load's parameters set at run time do what a compiled load does: at rest the sensor
    reads (robot + share x load) g, and in motion the wrench and torques of MuJoCo and Pinocchio
    models compiled with the scaled load. Returns the largest relative errors (static force,
    dynamic)."""
    sim = Carrying(robot, load, nominal)
    rng = np.random.default_rng(0)
    worst_static, worst_dynamic = 0.0, 0.0
    for s in (0.0, 0.37, 1.0):
        sim.set_share(s)
        for name in POSES:
            q = np.array(POSES[name]) * DEG
            _, _, tau = sim.sim.dynamics(q, np.zeros(6), np.zeros(6))
            qdd = sim.sim.forward(q, np.zeros(6), tau)  # holding still under the gravity torques
            force, _ = sim.sim.sensor_reading()
            weight = -(robot.total_mass() + s * load.mass) * robot.gravity
            worst_static = max(worst_static, float(np.max(np.abs(force - weight))) / float(np.linalg.norm(weight)))
            assert np.max(np.abs(qdd)) < 1e-9, qdd
        for _ in range(5):
            q, qd, qdd = rng.uniform(-np.pi, np.pi, 6), rng.uniform(-2, 2, 6), rng.uniform(-5, 5, 6)
            got = np.concatenate(sim.sim.dynamics(q, qd, qdd))
            for engine in (MujocoRobot(robot, scaled(load, s)), PinocchioRobot(robot, scaled(load, s))):
                want = np.concatenate(engine.dynamics(q, qd, qdd))
                worst_dynamic = max(worst_dynamic, float(np.max(np.abs(got - want)) / np.max(np.abs(want))))
    assert worst_static < 1e-9 and worst_dynamic < 1e-9, (worst_static, worst_dynamic)
    return worst_static, worst_dynamic


def rest_transient(robot, rows):
    """Before the grasp (t < 0.3 s, at rest at A, nothing carried): the largest joint tracking
    error (rad) and the largest difference between the simulated base wrench and the model's at
    the logged (q, qd_cmd, qdd_ff) (N, N*m)."""
    model = PinocchioRobot(robot)
    q_a = cycle(0.0)[0]
    tracking, force, moment = 0.0, 0.0, 0.0
    for row in rows[rows[:, 0] < TARE - DT / 2]:
        f, mo, _ = model.dynamics(row[1:7], row[7:13], row[13:19])
        tracking = max(tracking, float(np.max(np.abs(row[1:7] - q_a))))
        force = max(force, float(np.max(np.abs(row[19:22] - f))))
        moment = max(moment, float(np.max(np.abs(row[22:25] - mo))))
    return tracking, force, moment


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument("--out", type=pathlib.Path, default=ROOT / "validation" / "collision" / "carrying")
    args = parser.parse_args()
    began = time.monotonic()
    robot = robot_file.load(ROOT / "robots" / "kuka_kr1000.yaml")
    rng = np.random.default_rng(args.seed)
    args.out.mkdir(parents=True, exist_ok=True)
    index = {"columns": COLUMNS + ["load_share"], "dt": DT, "cycles": [], "trials": []}

    cycles = []
    for _ in range(CYCLES):
        load = random_load(rng)
        cycles.append((load, nominal_load(load, rng)))
    statics = np.max([check_statics(robot, load, nominal) for load, nominal in cycles], axis=0)
    all_rows, transient = [], (0.0, 0.0, 0.0)
    for load, nominal in cycles:
        sim = Carrying(robot, load, nominal)
        rows = sim.finished([sim.step() for _ in range(int(round(CYCLE_S / DT)))])
        all_rows.extend(rows)
        transient = np.maximum(transient, rest_transient(robot, np.array(rows)))
        index["cycles"].append({"rows": len(rows), "load": {"true": described(load), "nominal": described(nominal)},
                                "events": EVENTS})
    # Started at rest at A on an exact model: nothing to settle before the grasp.
    assert transient[0] < 1e-9 and transient[1] < 1e-6 and transient[2] < 1e-6, transient
    f32z.write(args.out / "cycles.f32z", all_rows)

    trials = []
    for peak in FORCES:
        for kind in PROFILES:
            for _ in range(TRIALS_PER_CASE):
                load = random_load(rng)
                trials.append((peak, kind, load, nominal_load(load, rng), float(rng.uniform(*ONSETS))))
    all_rows = []
    for peak, kind, load, nominal, onset in trials:
        sim = Carrying(robot, load, nominal)
        rows = [sim.step() for _ in range(int(round(onset / DT)))]
        link, point, direction, t0 = push(sim, robot, rng, kind, peak, AFTER_ONSET, rows)
        all_rows.extend(sim.finished(rows))
        index["trials"].append({
            "rows": len(rows), "load": {"true": described(load), "nominal": described(nominal)},
            "events": [e for e in EVENTS if e["t"] <= rows[-1][0]],
            "peak_n": peak, "profile": kind, "onset_s": t0, "link": link + 1,
            "point_link_frame": point.tolist(), "direction_link_frame": direction.tolist()})
    f32z.write(args.out / "trials.f32z", all_rows)
    (args.out / "index.json").write_text(json.dumps(index, indent=1) + "\n")
    size = sum(p.stat().st_size for p in args.out.iterdir()) / 1e6
    print(f"{len(cycles)} contact-free cycles, {len(trials)} contact trials carrying 100-1000 kg -> {args.out} "
          f"({size:.1f} MB, {time.monotonic() - began:.0f} s); run-time load checks: static force {statics[0]:.1e}, "
          f"dynamics {statics[1]:.1e} of scale; before the grasp: tracking {transient[0]:.1e} rad, "
          f"wrench residual {transient[1]:.1e} N, {transient[2]:.1e} N*m")


if __name__ == "__main__":
    main()
