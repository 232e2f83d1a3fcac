#!/usr/bin/env bash
# Builds rnea_bench against the pin wheel's own headers and libraries (its cmeel prefix) and
# Eigen from the cmeel-eigen wheel, both in validation/.venv. Prints the binary's path.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
bash "$root/validation/setup.sh"
py="$root/validation/.venv/bin/python"
"$root/validation/.venv/bin/pip" install --quiet --disable-pip-version-check -r "$here/requirements.txt"
prefix="$("$py" -c 'import cmeel, os; print(os.path.join(os.path.dirname(cmeel.__file__), "..", "cmeel.prefix"))')"
prefix="$(cd "$prefix" && pwd)"
out="$root/target/pinocchio"
mkdir -p "$out"
# -O3 and the baseline target, as cargo's release profile uses for the Rust side.
# The compile definitions are those the wheel's CMake target pinocchio::pinocchio_default exports.
g++ -std=c++17 -O3 -DNDEBUG -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 \
  -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12 -DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION \
  -I"$prefix/include" -I"$prefix/include/eigen3" \
  "$here/rnea_bench.cpp" -o "$out/rnea_bench" \
  -L"$prefix/lib" -Wl,-rpath,"$prefix/lib" -lpinocchio_default 2> "$out/build.log" || { cat "$out/build.log" >&2; exit 1; }
echo "$out/rnea_bench"
