#!/usr/bin/env bash
# Benchmark (not a test): plain dynamics on the same packing in granmod and in Debian's LAMMPS
# (both pair styles), on 1 and 2 cores, as particle-steps per second; median of REPEATS runs each.
# One-core runs go once on each of cores 0 and 1 (taskset), and the faster core's median is the
# "1 core" of the ratios: the virtual cores of a shared machine do not always run at one speed,
# and an unpinned run lands on either. Also two independent one-thread granmod runs at once, for
# what the machine gives two cores that share no memory.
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

pin=()  # the command prefix that pins a one-core run, set per run below
advance() {  # LAW THREADS OUT.json: one granmod run
  "${pin[@]}" "$granmod" advance "$packing" --steps "$steps" --dt "$dt" --law "$1" --threads "$2" --format json --quiet >"$3"
}
rate_sum() {  # OUT.json...: the sum of their particle-steps per second, then the slowest and fastest
  /usr/bin/python3 -c "import json,sys; r=[json.load(open(f))['particle_steps_per_second'] for f in sys.argv[1:]]; print(sum(r), min(r), max(r))" "$@"
}
granmod_rate() {  # LAW THREADS: one run
  # The JSON is parsed after the run: a Python starting up beside a 2-thread run would take one
  # of the two cores from it.
  advance "$1" "$2" "$work/advance.json"
  rate_sum "$work/advance.json" | cut -d' ' -f1
}
side_by_side_rate() {  # two independent one-thread runs at once: the sum of their rates, the slower, the faster
  advance frictional 1 "$work/a.json" &
  advance frictional 1 "$work/b.json"
  wait
  rate_sum "$work/a.json" "$work/b.json"
}
lammps_rate() {  # STYLE PROCS: one run
  # One rank: --bind-to none keeps it on the core taskset gave mpirun (Open MPI binds it to core 0
  # otherwise); two ranks: Open MPI's default, one per core.
  local bind=()
  if [ "$2" = 1 ]; then bind=(--bind-to none); fi
  (cd "$work/$1" && "${pin[@]}" mpirun --allow-run-as-root --oversubscribe "${bind[@]}" -np "$2" lmp -in in.granmod -log none 2>/dev/null) \
    | awk -v n="$atoms" -v s="$steps" '/^Loop time of/ {print n * s / $4}'
}
for style in granular gran/hertz/history; do
  "$granmod" export-lammps "$packing" --out "$work/$style" --dt "$dt" --steps "$steps" --style "$style" >/dev/null
done

echo "packing $packing: $atoms particles, $steps steps of $dt s, median of $repeats runs"
# The codes take turns within each repeat, so a change in the shared machine's speed between
# repeats falls on all of them alike.
cores=(0 1)
if ! command -v taskset >/dev/null || [ "$(nproc)" -lt 2 ]; then
  cores=(any)
  echo "bench: one-core runs not pinned (needs taskset and 2 cores)" >&2
fi
one_core() {  # KEY CORE COMMAND...: one pinned one-core run
  if [ "$2" = any ]; then pin=(); else pin=(taskset -c "$2"); fi
  echo "$1c$2 $("${@:3}")"
  pin=()
}
for _ in $(seq "$repeats"); do
  for core in "${cores[@]}"; do
    one_core g1 "$core" granmod_rate frictional 1
    one_core f1 "$core" granmod_rate frictionless 1
    one_core l1 "$core" lammps_rate granular 1
    one_core h1 "$core" lammps_rate gran/hertz/history 1
  done
  echo "g2 $(granmod_rate frictional 2)"
  echo "f2 $(granmod_rate frictionless 2)"
  echo "l2 $(lammps_rate granular 2)"
  echo "h2 $(lammps_rate gran/hertz/history 2)"
  echo "s2 $(side_by_side_rate)"
done >"$work/runs.txt"
rate() { awk -v key="$1" -v column="${2:-2}" '$1 == key {print $column}' "$work/runs.txt" | median; }
faster_core() {  # KEY: the larger of the per-core medians
  local best=0 core
  for core in "${cores[@]}"; do best=$(printf '%s\n%s\n' "$best" "$(rate "$1c$core")" | sort -g | tail -1); done
  echo "$best"
}
per_core() {  # KEY: the per-core medians, "a / b"
  local out="" core
  for core in "${cores[@]}"; do out="$out${out:+ / }$(printf '%.4g' "$(rate "$1c$core")")"; done
  echo "$out"
}
g1=$(faster_core g1); f1=$(faster_core f1); l1=$(faster_core l1); h1=$(faster_core h1)
g2=$(rate g2); f2=$(rate f2); l2=$(rate l2); h2=$(rate h2); s2=$(rate s2); s_slow=$(rate s2 3); s_fast=$(rate s2 4)
printf '%-48s %22s %12s\n' "code / contact law" "1 core: core ${cores[*]}" "2 cores"
printf '%-48s %22s %12.4g\n' "granmod hertz-mindlin-coulomb" "$(per_core g1)" "$g2"
printf '%-48s %22s %12.4g\n' "granmod hertz (frictionless scene)" "$(per_core f1)" "$f2"
printf '%-48s %22s %12.4g\n' "LAMMPS granular (hertz/material, mindlin/force)" "$(per_core l1)" "$l2"
printf '%-48s %22s %12.4g\n' "LAMMPS gran/hertz/history" "$(per_core h1)" "$h2"
printf '%-48s %22s %12.4g\n' "granmod, two 1-core runs side by side (sum)" "" "$s2"
printf '%-48s %22s %12s\n' "  the same, the slower and the faster run" "" "$(printf '%.4g / %.4g' "$s_slow" "$s_fast")"
echo "ratios below: \"1 core\" is the faster core's median"
/usr/bin/python3 - "$g1" "$g2" "$f1" "$l1" "$h1" "$s2" "$s_slow" "$s_fast" <<'PY'
import sys
g1, g2, f1, l1, h1, s2, s_slow, s_fast = map(float, sys.argv[1:])
best = max(l1, h1)
print(f"granmod / faster LAMMPS style, 1 core: {g1 / best:.2f} (target >= 2)")
print(f"granmod 2 cores / 1 core: {g2 / g1:.2f} (target >= 1.8)")
print(f"two independent 1-core runs / 1 core: {s2 / g1:.2f} (what the machine gives processes that share no memory)")
print(f"granmod 2 cores / two independent 1-core runs: {g2 / s2:.2f} (1 would be nothing lost to what the threads share; "
      f"twice it, {2 * g2 / s2:.2f}, is the 2-core speed-up over the mean core as the machine ran them)")
print(f"slower / faster of the two side-by-side runs: {s_slow / s_fast:.2f} (below 1: the cores ran at different speeds, "
      f"and no 2-core run can beat 1 + that ratio of the faster)")
print(f"frictionless / frictional scene, granmod 1 core: {f1 / g1:.2f}")
PY
