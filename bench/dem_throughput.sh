#!/usr/bin/env bash
# Benchmark (not a test): plain dynamics on the same packing in granmod and in Debian's LAMMPS
# (both pair styles), on 1 and 2 cores, as particle-steps per second; median of REPEATS runs each.
#   bash bench/dem_throughput.sh PACKING.json [STEPS=2000] [REPEATS=3] [DT=2e-8]
# Needs a built tree (build/release, from scripts/quickstart run) and `apt-get install lammps`.
set -euo pipefail
packing=$1
steps=${2:-2000}
repeats=${3:-3}
dt=${4:-2e-8}
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
granmod=${GRANMOD:-$root/build/release/granmod}
command -v lmp >/dev/null || { echo "bench: lmp not found; apt-get install lammps" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

median() { sort -g | awk '{v[NR]=$1} END {print v[int((NR+1)/2)]}'; }
atoms=$(/usr/bin/python3 -c "import json,sys; print(len(json.load(open(sys.argv[1]))['particles']['x']))" "$packing")

granmod_rate() {  # LAW THREADS
  for _ in $(seq "$repeats"); do
    "$granmod" advance "$packing" --steps "$steps" --dt "$dt" --law "$1" --threads "$2" --format json \
      | /usr/bin/python3 -c "import json,sys; print(json.load(sys.stdin)['particle_steps_per_second'])"
  done | median
}
lammps_rate() {  # STYLE PROCS
  "$granmod" export-lammps "$packing" --out "$work/$1" --dt "$dt" --steps "$steps" --style "$1" >/dev/null
  for _ in $(seq "$repeats"); do
    (cd "$work/$1" && mpirun --allow-run-as-root --oversubscribe -np "$2" lmp -in in.granmod -log none 2>/dev/null) \
      | awk -v n="$atoms" -v s="$steps" '/^Loop time of/ {print n * s / $4}'
  done | median
}

echo "packing $packing: $atoms particles, $steps steps of $dt s, median of $repeats runs"
printf '%-44s %14s %14s\n' "code / contact law" "1 core" "2 cores"
g1=$(granmod_rate frictional 1); g2=$(granmod_rate frictional 2)
f1=$(granmod_rate frictionless 1); f2=$(granmod_rate frictionless 2)
l1=$(lammps_rate granular 1); l2=$(lammps_rate granular 2)
h1=$(lammps_rate gran/hertz/history 1); h2=$(lammps_rate gran/hertz/history 2)
printf '%-44s %14.4g %14.4g\n' "granmod hertz-mindlin-coulomb" "$g1" "$g2"
printf '%-44s %14.4g %14.4g\n' "granmod hertz (frictionless scene)" "$f1" "$f2"
printf '%-44s %14.4g %14.4g\n' "LAMMPS granular (hertz/material, mindlin/force)" "$l1" "$l2"
printf '%-44s %14.4g %14.4g\n' "LAMMPS gran/hertz/history" "$h1" "$h2"
/usr/bin/python3 - "$g1" "$g2" "$f1" "$l1" "$h1" <<'PY'
import sys
g1, g2, f1, l1, h1 = map(float, sys.argv[1:])
best = max(l1, h1)
print(f"granmod / faster LAMMPS style, 1 core: {g1 / best:.2f} (target >= 2)")
print(f"granmod 2 cores / 1 core: {g2 / g1:.2f} (target >= 1.8)")
print(f"frictionless / frictional scene, granmod 1 core: {f1 / g1:.2f}")
PY
