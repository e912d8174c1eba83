#!/usr/bin/env bash
# Benchmark (not a test): preparation steps of identical spheres against two sizes (50:50 by
# number, the same number-mean diameter) at each size ratio, frictionless and frictional, a
# few seeds each, run one after another (issue 43: the ratio-1.4 scene within 2x the steps).
#   bash bench/scene_preparation.sh [N=2000] [P0=1e5] [RATIOS="1 1.4 2 3"] [MUS="0 0.3"] [SEEDS="1 2 3"]
set -euo pipefail
n=${1:-2000}
p0=${2:-1e5}
ratios=${3:-1 1.4 2 3}
mus=${4:-0 0.3}
seeds=${5:-1 2 3}
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
granmod=${GRANMOD:-$root/build/release/granmod}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
printf '%8s %6s %5s %10s %10s %8s %8s %8s %8s\n' mu_prep ratio seed converged steps wall_s phi Z_star rattlers
for mu in $mus; do
  for ratio in $ratios; do
    for seed in $seeds; do
      sizes=(--sizes two --size-ratio "$ratio")
      [ "$ratio" = 1 ] && sizes=()
      "$granmod" pack --n "$n" --p0 "$p0" --mu-prep "$mu" --seed "$seed" "${sizes[@]}" --out "$work/p.json" \
        --format json --quiet >"$work/s.json" || true
      /usr/bin/python3 - "$work/s.json" "$mu" "$ratio" "$seed" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
print(f"{sys.argv[2]:>8} {sys.argv[3]:>6} {sys.argv[4]:>5} {str(s['converged']):>10} {s['steps']:>10} "
      f"{s['wall_seconds']:>8.1f} {s['phi']:>8.4f} {s['Z_star']:>8.3f} {s['rattler_fraction']:>8.3f}")
PY
    done
  done
done
