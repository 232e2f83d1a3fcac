#!/usr/bin/env bash
# The one pass against Pinocchio's rnea, robot by robot, each pair timed seconds apart and the
# same way (best of 7 runs of 2e6 calls: examples/time_one_pass.rs, benches/pinocchio): this
# machine's speed drifts by tens of percent over minutes, so ratios of timings taken minutes
# apart (criterion's, then Pinocchio's) can be off by as much. Called by benches/run.sh;
# writes RESULTS/adjacent.txt: stem ours_ns pinocchio_ns.
set -euo pipefail
cd "$(dirname "$0")/.."
results=$1
bench=$2
cargo build -q --release --example time_one_pass
: > "$results/adjacent.txt"
for file in robots/*.yaml benches/robots/*.yaml; do
  stem=$(basename "$file" .yaml)
  fixture=validation/fixtures/$stem.csv
  [ -f "$fixture" ] || fixture=$results/chain_fixtures/$stem.csv
  ours=$(target/release/examples/time_one_pass "$stem")
  theirs=$("$bench" "$results/$stem.model" "$fixture" --rnea-only | awk '{print $1}')
  echo "$stem $ours $theirs" >> "$results/adjacent.txt"
  echo "$stem: ours $ours ns, Pinocchio $theirs ns" >&2
done
