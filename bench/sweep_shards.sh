#!/usr/bin/env bash
# Benchmark (not a test): one grid three ways on this machine, in turns: one process with
# --jobs 2, two shards by hand at once (--shard 0/2, 1/2, one job each), and a job array on a
# local single-node Slurm (tests/sweep/local_slurm.sh, root only) with one task per unit. Prints
# the wall seconds of each, the points computed and the preparation steps (which do not depend
# on the machine), and checks the three tables equal but for the seconds.
#   bash bench/sweep_shards.sh GRANMOD [GRID...]   (default grid: --scale small)
set -euo pipefail
granmod=$(realpath "$1"); shift
grid=("$@")
[ ${#grid[@]} -gt 0 ] || grid=(--scale small)
work=$(mktemp -d)
source "$(dirname "$0")/../tests/sweep/local_slurm.sh"
trap 'stop_local_slurm; rm -rf "$work"' EXIT
timed() {  # timed NAME COMMAND...: the command's wall seconds into $work/NAME.seconds
  local start end
  start=$(date +%s.%N)
  "${@:2}"
  end=$(date +%s.%N)
  echo "$end - $start" | /usr/bin/python3 -c "import sys; print(eval(sys.stdin.read()))" >"$work/$1.seconds"
}
timed jobs "$granmod" sweep "${grid[@]}" --jobs 2 --quiet --out "$work/jobs" >/dev/null
shards() {
  "$granmod" sweep "${grid[@]}" --shard 0/2 --quiet --out "$work/shards" >/dev/null &
  "$granmod" sweep "${grid[@]}" --shard 1/2 --quiet --out "$work/shards" >/dev/null
  wait
}
timed shards shards
start_local_slurm "$work/cluster"
array() {
  local out ids
  out=$("$granmod" sweep "${grid[@]}" --submit slurm --out "$work/array")
  ids=$(sed -n 's/.*submitted array job \([0-9]*\) .* and merge job \([0-9]*\) after.*/\1 \2/p' <<<"$out")
  # shellcheck disable=SC2086
  wait_for_jobs 3600 $ids
}
timed array array
/usr/bin/python3 - "$work" <<'PY'
import csv, sys
work = sys.argv[1]
tables = {}
for way in ("jobs", "shards", "array"):
    rows = list(csv.DictReader(open(f"{work}/{way}/sweep.csv")))
    seconds = float(open(f"{work}/{way}.seconds").read())
    steps = sum(int(r["preparation_steps"]) for r in rows)
    points = sum(float(r["point_seconds"]) for r in rows)
    print(f"{way:7s} {seconds:7.1f} s wall, {len(rows)} points, {steps} preparation steps, "
          f"{points:.1f} s summed over the points")
    tables[way] = [{k: v for k, v in r.items() if "seconds" not in k} for r in rows]
assert tables["jobs"] == tables["shards"] == tables["array"], "the tables differ"
print("the three tables are equal but for the seconds")
PY
