"""Compares freshly generated reference data with the committed fixtures, so a fixture can
never go stale: same columns, the same inputs (joint states, torques, payloads) to 1e-14 of
each input column's scale, and outputs equal to 1e-12 of their scale. The inputs are not held
to the last bit: the random payloads are drawn through matrix products and norms, whose last
bits depend on the CPU's BLAS kernels (an AVX-512 machine's differ from an AVX2 one's by an
ulp or two).

    python compare_fixtures.py COMMITTED_DIR FRESH_DIR
    python compare_fixtures.py --plain COMMITTED.csv FRESH.csv   (every column, 1e-9 of its scale)
    python compare_fixtures.py --f32 COMMITTED_DIR FRESH_DIR      (collision data, .f32z tables)
    python compare_fixtures.py --logs COMMITTED_DIR FRESH_DIR     (CSV logs and index.json)
"""

import csv
import json
import pathlib
import sys

import numpy as np

import f32z

TOLERANCE = 1e-12
INPUT_TOLERANCE = 1e-14


def read(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    return rows[0], np.array(rows[1:], dtype=float)


def json_close(a, b, path="index.json"):
    """None if two JSON documents are equal but for floats within 1e-12 of their magnitude
    (numpy's BLAS rounds the last bits by CPU), else where they first differ."""
    if isinstance(a, float) or isinstance(b, float):
        numbers = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in (a, b))
        if numbers and abs(a - b) <= 1e-12 * max(abs(a), abs(b)) + 1e-15:
            return None
        return f"{path}: {a!r} against {b!r}"
    if isinstance(a, dict) and isinstance(b, dict):
        if a.keys() != b.keys():
            return f"{path}: keys {sorted(a)} against {sorted(b)}"
        return next((d for k in a if (d := json_close(a[k], b[k], f"{path}.{k}"))), None)
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return f"{path}: {len(a)} items against {len(b)}"
        return next((d for i, (x, y) in enumerate(zip(a, b)) if (d := json_close(x, y, f"{path}[{i}]"))), None)
    return None if a == b else f"{path}: {a!r} against {b!r}"


def compare_plain(committed, fresh, tolerance=1e-9):
    """Recorded simulations: same columns and rows, each column equal to 1e-9 of its scale."""
    h1, a = read(committed)
    h2, b = read(fresh)
    if h1 != h2 or a.shape != b.shape:
        sys.exit(f"{committed}: columns or row count changed; rerun the script that made it")
    s = np.maximum(np.max(np.abs(a), axis=0), 1e-9)
    err = float(np.max(np.abs(a - b) / s))
    if err > tolerance:
        sys.exit(f"{committed}: moved by {err:.2e} of a column's scale; rerun the script that made it")
    print(f"{pathlib.Path(committed).name}: up to date ({a.shape[0]} rows, largest change {err:.1e} of scale)")


def compare_f32(committed, fresh):
    """The collision datasets are float32: regenerated with the pinned engines they must match
    to the last bit, or to 1e-6 of each column's scale where a library rounds differently.
    A folder's tables and index.json (collision_data.py's, or carrying_data.py's in carrying/),
    its floats to 1e-12 of their magnitude (`json_close`)."""
    committed, fresh = pathlib.Path(committed), pathlib.Path(fresh)
    script = "validation/carrying_data.py" if committed.name == "carrying" else "validation/collision_data.py"
    for path in sorted(committed.glob("*.f32z")):
        a = f32z.read(path).astype(float)
        b = f32z.read(fresh / path.name).astype(float)
        if a.shape != b.shape:
            sys.exit(f"{path}: {a.shape[0]} rows, regenerated {b.shape[0]}; rerun {script}")
        err = float(np.max(np.abs(a - b) / np.maximum(np.max(np.abs(a), axis=0), 1e-9)))
        if err > 1e-6:
            sys.exit(f"{path}: moved by {err:.2e} of a column's scale; rerun {script}")
        print(f"{path.name}: up to date ({a.shape[0]} rows, largest change {err:.1e} of scale)")
    difference = json_close(json.loads((committed / "index.json").read_text()),
                            json.loads((fresh / "index.json").read_text()))
    if difference:
        sys.exit(f"{committed}/index.json changed ({difference}); rerun {script}")


def compare_logs(committed, fresh):
    """Simulated logs (drive_identification_data.py's): every CSV the generator wrote, as
    `compare_plain` compares them, and index.json as `compare_f32` does."""
    committed, fresh = pathlib.Path(committed), pathlib.Path(fresh)
    for path in sorted(fresh.glob("*.csv")):
        if not (committed / path.name).exists():
            sys.exit(f"{committed / path.name}: not committed; rerun the script that made {path.name}")
        compare_plain(committed / path.name, path)
    difference = json_close(json.loads((committed / "index.json").read_text()),
                            json.loads((fresh / "index.json").read_text()))
    if difference:
        sys.exit(f"{committed}/index.json changed ({difference}); rerun the script that made it")


def main():
    if sys.argv[1] == "--logs":
        compare_logs(sys.argv[2], sys.argv[3])
        return
    if sys.argv[1] == "--f32":
        compare_f32(sys.argv[2], sys.argv[3])
        return
    if sys.argv[1] == "--plain":
        compare_plain(sys.argv[2], sys.argv[3])
        return
    committed, fresh = (pathlib.Path(p) for p in sys.argv[1:3])
    names = sorted(p.name for p in fresh.glob("*.csv"))
    if names != sorted(p.name for p in committed.glob("*.csv")):
        sys.exit(f"fixture files differ: committed {sorted(p.name for p in committed.glob('*.csv'))}, fresh {names}")
    for name in names:
        h1, a = read(committed / name)
        h2, b = read(fresh / name)
        if h1 != h2 or a.shape != b.shape:
            sys.exit(f"{name}: columns or row count changed; regenerate with validation/make_fixtures.py")
        # The inputs lead: the joint state, (joint-space fixtures) the torques, then (payload and
        # joint-space fixtures) the payload's pl_ columns.
        n_inputs = sum(1 for h in h1 if h.startswith(("q", "tau", "pl_")))
        inputs_a, inputs_b = a[:, :n_inputs], b[:, :n_inputs]
        input_scale = np.maximum(np.max(np.abs(inputs_a), axis=0), 1e-300)
        moved = float(np.max(np.abs(inputs_a - inputs_b) / input_scale)) if n_inputs else 0.0
        if moved > INPUT_TOLERANCE:
            sys.exit(f"{name}: the joint states, torques or payloads changed (by {moved:.1e} of a column's scale); regenerate with validation/make_fixtures.py")
        s = np.maximum(np.max(np.abs(a[:, n_inputs:]), axis=1, keepdims=True), 1e-9)
        err = float(np.max(np.abs(a[:, n_inputs:] - b[:, n_inputs:]) / s))
        if err > TOLERANCE:
            sys.exit(f"{name}: references moved by {err:.2e} of their scale; regenerate with validation/make_fixtures.py")
        print(f"{name}: up to date ({a.shape[0]} states, largest change {err:.1e} of scale)")


if __name__ == "__main__":
    main()
