#!/usr/bin/env bash
# Runs every benchmark and rewrites BENCHMARKS.md: criterion timings of the generated code and
# the f64 reference, Pinocchio's native rnea, crba and aba on the same robots, operation and instruction
# counts, and how time, operations, macro expansion and compile time scale with DOF.
# Takes about 45 minutes; needs nothing installed by hand (it makes validation/.venv).
set -euo pipefail
cd "$(dirname "$0")/.."
results=target/bench-results
rm -rf "$results" target/criterion
mkdir -p "$results"

echo "== criterion: generated code and reference" >&2
# After criterion, the same binary times each one pass beside its batches (throughput.txt).
DH_BENCH_THROUGHPUT="$results/throughput.txt" cargo bench --bench dynamics >&2
cargo bench -p dh-codegen --bench expansion >&2
cargo bench --bench collision >&2
cargo bench --bench payload >&2
cargo bench --bench trig >&2
cargo bench --bench regressor >&2

echo "== accuracy: the trig kernel against libm, f32 against f64" >&2
cargo run -q --release --example variant_accuracy > "$results/accuracy.jsonl"

echo "== operation counts" >&2
cargo run -q --release -p dh-codegen --example op_counts -- robots/*.yaml benches/robots/*.yaml > "$results/op_counts.jsonl"

echo "== instructions per call (callgrind, difference of two runs)" >&2
cargo build -q --release --example count_instructions
: > "$results/instructions.txt"
if command -v valgrind > /dev/null; then
  for f in base_wrench joint_torques gravity_wrench base_wrench_and_joint_torques; do
    a=$(valgrind --tool=callgrind --callgrind-out-file=/dev/null target/release/examples/count_instructions $f 10000 2>&1 | grep -o 'Collected : [0-9]*' | grep -o '[0-9]*')
    b=$(valgrind --tool=callgrind --callgrind-out-file=/dev/null target/release/examples/count_instructions $f 20000 2>&1 | grep -o 'Collected : [0-9]*' | grep -o '[0-9]*')
    echo "$f $(( (b - a) / 10000 ))" >> "$results/instructions.txt"
  done
fi

# pinocchio.txt: stem rnea_ns max_relative_difference crba_ns aba_ns ("-" where not timed:
# crba and aba only for robots/, against the generated mass_matrix and forward_dynamics).
echo "== Pinocchio rnea, crba, aba (C++)" >&2
bench=$(bash benches/pinocchio/build.sh)
py=validation/.venv/bin/python
$py validation/make_fixtures.py --states 64 --out "$results/chain_fixtures" benches/robots/*.yaml >&2
: > "$results/pinocchio.txt"
for file in robots/*.yaml benches/robots/*.yaml; do
  stem=$(basename "$file" .yaml)
  fixture=validation/fixtures/$stem.csv
  only=
  [ -f "$fixture" ] || { fixture=$results/chain_fixtures/$stem.csv; only=--rnea-only; }
  $py benches/pinocchio/export_model.py "$file" "$results/$stem.model"
  echo "$stem $("$bench" "$results/$stem.model" "$fixture" $only)" >> "$results/pinocchio.txt"
done

echo "== the Python module: batched joint_torques against a Python loop over pinocchio.rnea and the runtime model in Rust" >&2
# --no-build-isolation: the venv's pinned maturin builds it (found on PATH), nothing fetched.
PATH="$PWD/validation/.venv/bin:$PATH" CARGO_TARGET_DIR="$PWD/target/python" validation/.venv/bin/pip install --quiet --disable-pip-version-check \
  --no-build-isolation --no-deps --force-reinstall ./python >&2
$py python/bench.py > "$results/python.md"

echo "== one pass against rnea, each pair timed seconds apart" >&2
bash benches/adjacent.sh "$results" "$bench"

echo "== the one pass's two compiled copies (baseline target, AVX2), one after the other" >&2
: > "$results/copies.txt"
for file in robots/*.yaml benches/robots/*.yaml; do
  stem=$(basename "$file" .yaml)
  echo "$stem $(target/release/examples/time_one_pass "$stem" --copies)" >> "$results/copies.txt"
done

echo "== compile time of the generated code (rustc -O, per chain)" >&2
cargo build -q --release -p dh-dynamics
: > "$results/compile_time.txt"
for n in 2 6 12 24 48; do
  cargo run -q --release -p dh-codegen --example expand -- benches/robots/chain_$n.yaml > "$results/chain_$n.rs"
  start=$(date +%s.%N)
  rustc --edition 2021 --crate-type lib -C opt-level=3 --crate-name chain_$n \
    --extern dh_dynamics=target/release/libdh_dynamics.rlib -L dependency=target/release/deps \
    "$results/chain_$n.rs" -o "$results/libchain_$n.rlib"
  end=$(date +%s.%N)
  echo "chain_$n $(echo "$end - $start" | bc)" >> "$results/compile_time.txt"
done

python3 benches/report.py "$results" > BENCHMARKS.md
echo "BENCHMARKS.md written" >&2
