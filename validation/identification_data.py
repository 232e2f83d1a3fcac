"""Simulated data for evaluating identification on robots/kuka_kr1000.yaml.

The simulated robot differs from the file by more than the collision study's mismatch, drawn
per seed (uniform): every link's mass by up to 5 %, its centre of mass by up to 20 mm (a
random direction), and its inertia about the centre of mass by up to 20 % (each principal
moment scaled by its own factor, the axes kept). The controller and the monitor keep the
file's model, as in collision_data.py, whose simulation this reuses (MuJoCo, RK4 at 1 ms,
computed-torque feed-forward plus PD).

Per seed, in validation/identification/seed<k>/ (the collision datasets' format, so the Rust
evaluation loads them the same way):

  identification.f32z  60 s of contact-free excitation: the trajectory `dh excite` designed
                       for the file (validation/identification/excitation.csv, 100 Hz rows of
                       q, qd, qdd; cubic Hermite between rows), after 1 s to settle;
  free_*.f32z          one contact-free cycle of each production trajectory: what the
                       identification never saw (held out);
  trials.f32z          100 N contacts, ramps and impacts, on the production trajectories.

The sensor model (noise, offset, drift, quantisation) and encoder quantisation are applied by
the Rust evaluation from a seed (case-study/src/studies/identification.rs).

    python identification_data.py [--seeds 1 2 3] [--trials-per-case N] [--out DIR]
"""

import argparse
import copy
import csv
import json
import pathlib

import numpy as np

import collision_data as cd
import f32z
import robot_file

ROOT = pathlib.Path(__file__).resolve().parent.parent
EXCITATION = ROOT / "validation" / "identification" / "excitation.csv"
EXCITATION_SECONDS = 60.0


def perturbed(robot, rng):
    """A copy with masses off by up to 5 %, centres of mass by up to 20 mm and each principal
    moment of inertia by up to 20 %."""
    robot = copy.deepcopy(robot)
    for joint in robot.joints:
        link = joint.link
        link.mass *= 1.0 + rng.uniform(-0.05, 0.05)
        offset = rng.normal(size=3)
        link.com = link.com + offset / np.linalg.norm(offset) * rng.uniform(0.0, 0.020)
        moments, axes = np.linalg.eigh(link.inertia)
        moments = moments * (1.0 + rng.uniform(-0.2, 0.2, size=3))
        # Keep the scaled body possible: the largest moment at most the sum of the others.
        order = np.argsort(moments)
        if moments[order[2]] > moments[order[0]] + moments[order[1]]:
            moments[order[2]] = moments[order[0]] + moments[order[1]]
        link.inertia = axes @ np.diag(moments) @ axes.T
    return robot


def excitation_trajectory(path):
    """q, qd, qdd at any t from the 100 Hz rows: cubic Hermite of q with qd, of qd with qdd,
    and linear in qdd (the series is smooth; the error is far below the encoders' step)."""
    with open(path) as f:
        reader = csv.reader(f)
        header = next(reader)
        rows = np.array([[float(x) for x in r] for r in reader])
    n = (len(header) - 1) // 3
    t, q, qd, qdd = rows[:, 0], rows[:, 1:1 + n], rows[:, 1 + n:1 + 2 * n], rows[:, 1 + 2 * n:]
    h = t[1] - t[0]

    def hermite(y, dy, k, s):
        h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
        return h00 * y[k] + h10 * h * dy[k] + h01 * y[k + 1] + h11 * h * dy[k + 1]

    def trajectory(time):
        k = int(min(max(time // h, 0), len(t) - 2))
        s = (time - t[k]) / h
        return hermite(q, qd, k, s), hermite(qd, qdd, k, s), (1 - s) * qdd[k] + s * qdd[k + 1]

    return trajectory


def dataset(robot, simulated, excitation, out, rng, trials_per_case):
    out.mkdir(parents=True, exist_ok=True)
    index = {"mismatch": True, "columns": cd.COLUMNS, "dt": cd.DT, "window_s": cd.WINDOW,
             "onset_s": cd.ONSET, "free": [], "trials": []}
    # The trials first (nothing else draws from rng): the contact-free runs keep snapshots at
    # their starts (collision_data.py's run_cycles).
    trials = cd.draw_trials(rng, [100.0], trials_per_case)
    snapshots = {}
    for name, (trajectory, period) in cd.TRAJECTORIES.items():
        sim = cd.Simulation(robot, trajectory, simulated)
        starts = [cd.lead_steps(start) for _, _, trial, start in trials if trial == name]
        rows, snapshots[name] = cd.run_cycles(sim, period, starts)
        f32z.write(out / f"free_{name}.f32z", rows)
        index["free"].append({"trajectory": name, "file": f"free_{name}.f32z", "rows": len(rows), "seconds": period})
    sim = cd.Simulation(robot, excitation, simulated)
    for _ in range(int(round(1.0 / cd.DT))):
        sim.step()
    rows = [sim.step() for _ in range(int(round(EXCITATION_SECONDS / cd.DT)))]
    f32z.write(out / "identification.f32z", rows)
    index["identification"] = {"file": "identification.f32z", "rows": len(rows), "seconds": EXCITATION_SECONDS}
    all_rows = cd.run_trials(lambda trajectory: cd.Simulation(robot, trajectory, simulated),
                             robot, trials, snapshots, rng, index)
    f32z.write(out / "trials.f32z", all_rows)
    index["trials_file"] = "trials.f32z"
    index["simulated_robot"] = [{"mass": j.link.mass, "com": j.link.com.tolist(), "inertia": j.link.inertia.tolist()}
                                for j in simulated.joints]
    (out / "index.json").write_text(json.dumps(index, indent=1) + "\n")
    return len(trials)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    parser.add_argument("--trials-per-case", type=int, default=12)
    parser.add_argument("--out", type=pathlib.Path, default=ROOT / "validation" / "identification")
    args = parser.parse_args()
    robot = robot_file.load(ROOT / "robots" / "kuka_kr1000.yaml")
    excitation = excitation_trajectory(EXCITATION)
    for seed in args.seeds:
        simulated = perturbed(robot, np.random.default_rng(5000 + seed))
        out = args.out / f"seed{seed}"
        trials = dataset(robot, simulated, excitation, out, np.random.default_rng(6000 + seed), args.trials_per_case)
        print(f"seed {seed}: {EXCITATION_SECONDS:.0f} s excitation, {len(cd.TRAJECTORIES)} production cycles, "
              f"{trials} contacts of 100 N -> {out}")


if __name__ == "__main__":
    main()
