#!/usr/bin/env bash
# Benchmark (not a test): two granmod binaries, A and B, taking turns on the same packing
# (`granmod advance`, plain dynamics), so that the shared machine's changes of speed fall on
# both alike. Prints each pair of rates (particle-steps per second), the median of each, and the
# median of the pairwise ratios B/A, which holds up best when the machine drifts during the runs.
#   bash bench/ab_advance.sh A B PACKING.json [PAIRS=10] [THREADS=2] [STEPS=2000] [DT=2e-8]
set -euo pipefail
a=$1 b=$2 packing=$3
pairs=${4:-10} threads=${5:-2} steps=${6:-2000} dt=${7:-2e-8}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
rate() {  # BINARY OUT.json: one run
  "$1" advance "$packing" --steps "$steps" --dt "$dt" --threads "$threads" --format json >"$2"
}
for k in $(seq "$pairs"); do
  rate "$a" "$work/a$k.json"
  rate "$b" "$work/b$k.json"
done
# Parsed after all runs: a Python starting beside a run would take a core from it.
/usr/bin/python3 - "$work" "$pairs" <<'PY'
import json, statistics, sys
work, pairs = sys.argv[1], int(sys.argv[2])
rate = lambda f: json.load(open(f))["particle_steps_per_second"]
a = [rate(f"{work}/a{k}.json") for k in range(1, pairs + 1)]
b = [rate(f"{work}/b{k}.json") for k in range(1, pairs + 1)]
print("A B")
for x, y in zip(a, b):
    print(f"{x:.4g} {y:.4g}")
ratios = [y / x for x, y in zip(a, b)]
print(f"median A {statistics.median(a):.4g}, B {statistics.median(b):.4g}; "
      f"pairwise B/A median {statistics.median(ratios):.3f}, B ahead in {sum(r > 1 for r in ratios)} of {pairs}")
PY
