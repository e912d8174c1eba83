#!/usr/bin/env bash
# Benchmark (not a test): packings near jamming. For each p0 and mu_prep, one `granmod pack`
# (seed 1, one thread), two at a time; prints whether it converged, the steps, the state
# reached and the wall time, as a Markdown table.
#   bash bench/low_pressure.sh [N=200] [P0_LIST="10 100 1000"] [MU_LIST="0 0.3 1"]
set -euo pipefail
n=${1:-200}
p0s=${2:-10 100 1000}
mus=${3:-0 0.3 1}
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
granmod=${GRANMOD:-$root/build/release/granmod}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
runs=()
for p0 in $p0s; do
  for mu in $mus; do runs+=("$p0 $mu"); done
done
pack() {  # pack P0 MU: the run's JSON summary in $work/P0_MU.json
  "$granmod" pack --n "$n" --p0 "$1" --mu-prep "$2" --seed 1 --out "$work/$1_$2.packing.json" \
    --format json --quiet >"$work/$1_$2.json" 2>/dev/null || true
}
for ((k = 0; k < ${#runs[@]}; k += 2)); do
  pack ${runs[k]} &
  if ((k + 1 < ${#runs[@]})); then pack ${runs[k + 1]} & fi
  wait
done
echo "| p0 (Pa) | mu_prep | converged | servo iterations | steps | p (Pa) | q/p | unbalanced | Z* | wall (s) |"
echo "|---|---|---|---|---|---|---|---|---|---|"
for run in "${runs[@]}"; do
  set -- $run
  /usr/bin/python3 - "$work/$1_$2.json" "$1" "$2" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
print(f"| {sys.argv[2]} | {sys.argv[3]} | {'yes' if s['converged'] else 'no'} | {s['outer_iterations']} | "
      f"{s['steps']:,} | {s['pressure']:.5g} | {s['deviatoric_over_p']:.1e} | {s['unbalanced_force_ratio']:.1e} | "
      f"{s['Z_star']:.3f} | {s['wall_seconds']:.1f} |")
PY
done
