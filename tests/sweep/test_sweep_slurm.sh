#!/usr/bin/env bash
# A sweep on a real Slurm (issue 40): a single-node cluster started from Debian's packages runs
# the grid as a job array of 4 tasks (--protocol load: one chain of a mu_prep and seed each), the
# merge job rebuilds the tables, and they equal a one-machine run of the same grid in every column
# but the seconds; then a task killed mid-point by scancel, the array resubmitted, and the tables
# equal again. Skipped (77) where the daemons cannot run: not root, or no Slurm installed.
set -uo pipefail
granmod=$1
here=$(dirname "$0")
source "$here/../cli/common.sh"
source "$here/local_slurm.sh"
if [ "$(id -u)" -ne 0 ] || ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  echo "skipped: a local Slurm needs root and Debian's slurm-wlm and munge (the quick start installs them)"
  exit 77
fi
trap 'stop_local_slurm; rm -rf "$work"' EXIT
start_local_slurm "$work/cluster" || { cat "$work"/cluster/log/* 2>/dev/null; fail "the local Slurm did not start"; finish "sweep slurm"; exit 1; }

grid=(--n 500 --mu-prep 0,0.3 --p0 1e5,1e6 --seeds 1,2 --protocol load)
# The tables of folders A and B are equal but for wall times.
same_tables() {
  /usr/bin/python3 - "$1" "$2" <<'PY'
import csv, sys
for table in ("sweep.csv", "ladder.csv"):
    a, b = (list(csv.DictReader(open(f"{d}/{table}"))) for d in sys.argv[1:3])
    assert len(a) == len(b) > 0, (table, len(a), len(b))
    for x, y in zip(a, b):
        x = {k: v for k, v in x.items() if "seconds" not in k}
        y = {k: v for k, v in y.items() if "seconds" not in k}
        assert x == y, (table, x, y)
PY
}
# submit FOLDER: the array and its merge job; sets array_job and merge_job.
submit() {
  local out
  out=$("$granmod" sweep "${grid[@]}" --submit slurm --out "$1") || { fail "--submit slurm failed: $out"; return 1; }
  array_job=$(sed -n 's/.*submitted array job \([0-9]*\) .*/\1/p' <<<"$out")
  merge_job=$(sed -n 's/.*and merge job \([0-9]*\) after.*/\1/p' <<<"$out")
  [ -n "$array_job" ] && [ -n "$merge_job" ] || { fail "no job ids in: $out"; return 1; }
  grep -q "4 tasks" <<<"$out" || fail "not an array of 4 tasks: $out"
}
"$granmod" sweep "${grid[@]}" --quiet --out "$work/one" >/dev/null || fail "the one-machine sweep failed"

# The whole array, then its merge job.
submit "$work/array"
wait_for_jobs 300 "$array_job" "$merge_job" || fail "the array did not finish"
grep -q "the whole grid of 8" "$work"/array/slurm/merge_*.log || fail "merge job: $(cat "$work"/array/slurm/merge_*.log)"
same_tables "$work/one" "$work/array" || fail "the array's tables differ from the one-machine run's"
[ "$(ls "$work"/array/slurm/task_*.log | wc -l)" -eq 4 ] || fail "not 4 task logs"
computed=$(cat "$work"/array/slurm/task_*.log | grep -c " done in ")
[ "$computed" -eq 8 ] || fail "the tasks computed $computed points, not each of the 8 once"

# A task killed by the scheduler mid-point (task 2: the chain of mu_prep 0.3, seed 1), then the
# script resubmitted: only what is missing is computed, and the tables equal the one-machine run.
submit "$work/kill"
log="$work/kill/slurm/task_${array_job}_2.log"
start=$SECONDS
until [ -f "$log" ] && grep -q '^\[' "$log"; do
  [ $((SECONDS - start)) -lt 120 ] || { fail "task 2 never started"; break; }
  sleep 0.05
done
scancel "${array_job}_2"
wait_for_jobs 300 "$array_job" "$merge_job" || fail "the array with a killed task did not finish"
scontrol show job "${array_job}_2" | grep -q "JobState=CANCELLED" || fail "task 2 was not cancelled: $(scontrol show job "${array_job}_2")"
grep -q "missing: .*mu_0.3_p0_1e+06_seed_1" "$work"/kill/slurm/merge_*.log \
  || fail "the merge after the kill does not name the killed chain's point: $(cat "$work"/kill/slurm/merge_*.log)"
for f in "$work"/kill/points/*.json "$work"/kill/packings/*.json; do
  /usr/bin/python3 -c "import json, sys; json.load(open(sys.argv[1]))" "$f" || fail "$f is not whole JSON after the kill"
done
again=$(sbatch --parsable "$work/kill/slurm/sweep.sbatch") || fail "resubmitting the script failed"
wait_for_jobs 300 "${again%%;*}" || fail "the resubmitted array did not finish"
"$granmod" sweep --merge "$work/kill" >"$work/merged" || fail "merge after resubmission: $(cat "$work/merged")"
grep -q "the whole grid of 8" "$work/merged" || fail "merge after resubmission: $(cat "$work/merged")"
same_tables "$work/one" "$work/kill" || fail "the resubmitted array's tables differ from the one-machine run's"
leftovers=$(find "$work/kill" -name "*.tmp.*" | wc -l)
[ "$leftovers" -eq 0 ] || fail "$leftovers temporary files left: $(find "$work/kill" -name "*.tmp.*")"
finish "sweep slurm"
