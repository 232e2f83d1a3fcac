"""Writes seeded random robot files to tests/robots/: both conventions, revolute and
prismatic joints, every unit, random sensor poses, gravity and base links, and random
physically valid inertias with products of inertia. The Rust tests compile them with
dh_robot! and compare with Pinocchio and MuJoCo (make_fixtures.py --out ... tests/robots/*).

    python make_random_robots.py [--out DIR]
"""

import argparse
import pathlib

import numpy as np

from robot_file import rot_x, rot_y, rot_z

ROOT = pathlib.Path(__file__).resolve().parent.parent
CASES = [  # (dof, convention, length unit, angle unit, inertia unit)
    (1, "standard", "m", "rad", "kg*m^2"),
    (2, "modified", "mm", "deg", "kg*mm^2"),
    (3, "standard", "mm", "rad", "kg*m^2"),
    (5, "modified", "m", "deg", "kg*m^2"),
    (8, "standard", "m", "deg", "kg*mm^2"),
    (12, "modified", "mm", "rad", "kg*m^2"),
]


def num(v):
    return repr(round(float(v), 12))


CHAINS = [2, 6, 12, 24, 48]  # benches/robots/chain_<dof>.yaml, for the scaling benchmarks


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=pathlib.Path, default=ROOT,
                        help="write DIR/tests/robots and DIR/benches/robots (default: the repository's)")
    out = parser.parse_args().out
    rng = np.random.default_rng(424242)
    write_robots(rng, out / "tests" / "robots", [(f"random_robot_{k}", *case) for k, case in enumerate(CASES, start=1)])
    # Industrial-style chains: revolute joints, quarter-turn twists, modified D-H, metres.
    write_robots(np.random.default_rng(4848), out / "benches" / "robots",
                 [(f"chain_{n}", n, "modified", "m", "rad", "kg*m^2") for n in CHAINS], chain=True)


def write_robots(rng, out, cases, chain=False):
    out.mkdir(parents=True, exist_ok=True)
    for k, (name, dof, convention, length, angle, inertia_unit) in enumerate(cases, start=1):
        ls = 1000.0 if length == "mm" else 1.0
        ang = (lambda r: np.degrees(r)) if angle == "deg" else (lambda r: r)
        iu = 1e6 if inertia_unit == "kg*mm^2" else 1.0
        vec = lambda v, s=1.0: "[" + ", ".join(num(x * s) for x in v) + "]"
        lines = [
            f"# {name}: a seeded random robot, written by validation/make_random_robots.py.",
            f"name: {name}",
            f"convention: {convention}",
            f"units: {{length: {length}, angle: {angle}, inertia: {inertia_unit}}}",
            f"gravity: {vec([0, 0, -9.81] if chain else rng.normal(0, 5, 3))}",
            "sensor:",
            f"  origin: {vec(rng.uniform(-0.5, 0.5, 3), ls)}",
            f"  rpy: {vec([ang(a) for a in rng.uniform(-np.pi, np.pi, 3)])}",
        ]
        if k % 2 == 0 and not chain:
            lines += ["base:", f"  mass: {num(rng.uniform(1, 50))}", f"  com: {vec(rng.uniform(-0.3, 0.3, 3), ls)}",
                      "  inertia: {xx: 0.5, yy: 0.6, zz: 0.7}"]
        lines.append("joints:")
        for j in range(dof):
            prismatic = rng.random() < 0.3 and not chain
            alpha = rng.choice([0.0, np.pi / 2, -np.pi / 2] if chain else [0.0, np.pi / 2, -np.pi / 2, np.pi, rng.uniform(-np.pi, np.pi)])
            theta = 0.0 if chain else rng.choice([0.0, np.pi / 2, -np.pi / 2, rng.uniform(-np.pi, np.pi)])
            mass = rng.uniform(0.5, 20)
            x, y, z = rng.uniform(0.01, 0.2, 3) * mass * 0.05
            r = rot_z(rng.uniform(-3, 3)) @ rot_y(rng.uniform(-3, 3)) @ rot_x(rng.uniform(-3, 3))
            i = r @ np.diag([y + z, x + z, x + y]) @ r.T * iu
            lines += [
                f"  - type: {'prismatic' if prismatic else 'revolute'}",
                f"    alpha: {num(ang(alpha))}",
                f"    a: {num(rng.uniform(-0.5, 0.5) * ls)}",
                f"    d: {num(rng.uniform(-0.5, 0.5) * ls)}",
                f"    theta: {num(ang(theta))}",
                "    link:",
                f"      mass: {num(mass)}",
                f"      com: {vec(rng.uniform(-0.3, 0.3, 3), ls)}",
                f"      inertia: {{xx: {num(i[0, 0])}, yy: {num(i[1, 1])}, zz: {num(i[2, 2])}, "
                f"xy: {num(i[0, 1])}, xz: {num(i[0, 2])}, yz: {num(i[1, 2])}}}",
            ]
        (out / f"{name}.yaml").write_text("\n".join(lines) + "\n")
        print(f"{out / name}.yaml: {dof} DOF, {convention}")


if __name__ == "__main__":
    main()
