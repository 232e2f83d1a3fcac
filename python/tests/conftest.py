"""Shared by the tests: the repository's folders, and the validation harness's independent
readers (validation/robot_file.py reads robot files from the format's spec; engines.py maps one
to Pinocchio) on the import path."""

import pathlib
import sys

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]
VALIDATION = ROOT / "validation"
sys.path.insert(0, str(VALIDATION))

BUNDLED = sorted((ROOT / "robots").glob("*.yaml"))
RANDOM = sorted((ROOT / "tests" / "robots").glob("*.yaml"))
DRIVES = sorted((ROOT / "tests" / "drives").glob("*.yaml"))

# Our results against Pinocchio's, relative to the larger of the two's magnitude (and 1).
TOLERANCE = 1e-9


def assert_close(ours, theirs, what, tolerance=TOLERANCE):
    ours, theirs = np.asarray(ours), np.asarray(theirs)
    assert ours.shape == theirs.shape, f"{what}: shape {ours.shape}, Pinocchio's {theirs.shape}"
    scale = max(1.0, float(np.max(np.abs(theirs), initial=0.0)))
    error = float(np.max(np.abs(ours - theirs), initial=0.0)) / scale
    assert error <= tolerance, f"{what}: off by {error:.2e} of {scale:.3g}"


def random_states(n, count, seed, prismatic=None):
    """Joint positions, velocities and accelerations as validation/make_fixtures.py draws them."""
    rng = np.random.default_rng(seed)
    prismatic = np.zeros(n, bool) if prismatic is None else np.asarray(prismatic)
    q = np.where(prismatic, rng.uniform(-0.5, 0.5, (count, n)), rng.uniform(-np.pi, np.pi, (count, n)))
    return q, rng.uniform(-2.0, 2.0, (count, n)), rng.uniform(-5.0, 5.0, (count, n))
