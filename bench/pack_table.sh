#!/usr/bin/env bash
# Benchmark (not a test): time and force evaluations to make N-sphere packings at P0 for
# several preparation frictions, one after another.
#   bash bench/pack_table.sh [N=10000] [P0=1e5] [THREADS=1] [MU_LIST="0 0.1 1"]
set -euo pipefail
n=${1:-10000}
p0=${2:-1e5}
threads=${3:-1}
mus=${4:-0 0.1 1}
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
granmod=${GRANMOD:-$root/build/release/granmod}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
printf '%8s %10s %10s %12s %10s %8s %8s %8s %8s\n' mu_prep converged steps force_evals wall_s phi Z Z_star x0
for mu in $mus; do
  "$granmod" pack --n "$n" --p0 "$p0" --mu-prep "$mu" --seed 1 --threads "$threads" --out "$work/p.json" \
    --format json --quiet >"$work/s.json" || true
  /usr/bin/python3 - "$work/s.json" "$mu" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
print(f"{sys.argv[2]:>8} {str(s['converged']):>10} {s['steps']:>10} {s['force_evaluations']:>12} "
      f"{s['wall_seconds']:>10.1f} {s['phi']:>8.4f} {s['Z']:>8.3f} {s['Z_star']:>8.3f} {s['rattler_fraction']:>8.3f}")
PY
done
