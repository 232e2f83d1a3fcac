#!/usr/bin/env bash
# The one pass against Pinocchio's rnea, robot by robot, each pair timed seconds apart and the
# same way (best of 7 runs of 2e6 calls: examples/time_one_pass.rs, benches/pinocchio), two
# rounds of the pair, the best of each figure kept: this machine's speed drifts by tens of
# percent over minutes, so ratios of timings taken minutes apart (criterion's, then
# Pinocchio's) can be off by as much. Called by benches/run.sh;
# writes RESULTS/adjacent.txt: stem ours_ns pinocchio_ns, and for robots/ (which have reference
# fixtures for crba and aba) mass_matrix_ns crba_ns forward_dynamics_ns aba_ns ("-" elsewhere).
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
  # Two rounds of the pair, the best of each figure kept: a noisy moment on one side in one
  # round does not decide the ratio.
  rounds=
  for _ in 1 2; do
    if [ "$fixture" = "validation/fixtures/$stem.csv" ]; then
      # robots/: the joint-space functions too, against crba and aba, right after.
      read -r ours mm fd < <(target/release/examples/time_one_pass "$stem" --joint-space)
      read -r theirs _ crba aba _ < <("$bench" "$results/$stem.model" "$fixture")
    else
      ours=$(target/release/examples/time_one_pass "$stem")
      theirs=$("$bench" "$results/$stem.model" "$fixture" --rnea-only | awk '{print $1}')
      mm=- fd=- crba=- aba=-
    fi
    rounds+="$ours $theirs $mm $crba $fd $aba"$'\n'
  done
  read -r ours theirs mm crba fd aba < <(printf '%s' "$rounds" | awk '
    { for (i = 1; i <= NF; i++) if (NR == 1 || ($i != "-" && $i + 0 < best[i] + 0)) best[i] = $i }
    END { for (i = 1; i <= NF; i++) printf "%s%s", best[i], (i < NF ? " " : "\n") }')
  echo "$stem $ours $theirs $mm $crba $fd $aba" >> "$results/adjacent.txt"
  echo "$stem: ours $ours ns, Pinocchio $theirs ns; mass_matrix $mm, crba $crba; forward_dynamics $fd, aba $aba" >&2
done
