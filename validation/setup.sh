#!/usr/bin/env bash
# Creates validation/.venv with Pinocchio, MuJoCo, numpy, PyYAML, matplotlib,
# example-robot-data, and maturin and pytest (the Python module's build and tests) from PyPI
# (about 850 MB). Idempotent: reinstalls only when requirements.txt changed.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
venv="$here/.venv"
stamp="$venv/.requirements"
if [ -f "$stamp" ] && cmp -s "$stamp" "$here/requirements.txt"; then
  exit 0
fi
python3 -m venv "$venv"
"$venv/bin/pip" install --quiet --disable-pip-version-check -r "$here/requirements.txt"
cp "$here/requirements.txt" "$stamp"
