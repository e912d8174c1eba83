#!/usr/bin/env bash
# A sweep in shards by hand (issue 40): three shards at once into one folder, and two whole runs
# at once, write the same point files and tables as one run, each point computed once; --merge
# rebuilds the tables and names what is missing; --submit script writes the array's batch script;
# bad values of the cluster options are refused.
set -uo pipefail
granmod=$1
source "$(dirname "$0")/../cli/common.sh"
grid=(--n 64 --mu-prep 0.3,1 --p0 1e5,1e6 --seeds 1,2 --quiet)
same_tables() {
  /usr/bin/python3 - "$1" "$2" <<'PY'
import csv, glob, json, os, sys
def strip(d):  # what depends on the machine: wall times
    if isinstance(d, dict): return {k: strip(v) for k, v in d.items() if "second" not in k}
    if isinstance(d, list): return [strip(v) for v in d]
    return d
a, b = sys.argv[1:3]
names = sorted(os.path.basename(f) for f in glob.glob(f"{a}/points/*.json"))
assert names == sorted(os.path.basename(f) for f in glob.glob(f"{b}/points/*.json")) and len(names) == 8, names
for n in names:
    assert strip(json.load(open(f"{a}/points/{n}"))) == strip(json.load(open(f"{b}/points/{n}"))), n
for table in ("sweep.csv", "ladder.csv"):
    x, y = ([{k: v for k, v in r.items() if "seconds" not in k} for r in csv.DictReader(open(f"{d}/{table}"))] for d in (a, b))
    assert x == y and len(x) > 0, table
PY
}
"$granmod" sweep "${grid[@]}" --out "$work/one" >/dev/null || fail "the one-run sweep failed"
for i in 0 1 2; do "$granmod" sweep "${grid[@]}" --shard "$i/3" --out "$work/shards" >"$work/shard_$i" & done
wait
same_tables "$work/one" "$work/shards" || fail "three shards gave other points or tables than one run"
grep -q "shard 1/3: 3 points" "$work/shard_1" || fail "shard 1/3 output: $(cat "$work/shard_1")"
# Two whole runs at once: each unit claimed by one of them.
for i in 0 1; do "$granmod" sweep "${grid[@]}" --out "$work/twice" >"$work/twice_$i" & done
wait
same_tables "$work/one" "$work/twice" || fail "two runs at once gave other points or tables than one run"
computed=$(($(cat "$work"/twice_* | sed -n 's/.*, \([0-9]*\) computed here.*/\1/p' | paste -sd+)))
[ "$computed" = 8 ] || fail "two runs at once computed $computed points, not each of the 8 once: $(cat "$work"/twice_*)"
[ -z "$(ls "$work"/twice/points | grep -v '\.json$')" ] || fail "claims or temporaries left: $(ls "$work"/twice/points)"
# --merge: the whole grid, then with a point lost (status 1, the point named).
"$granmod" sweep --merge "$work/shards" >"$work/out" || fail "merge: $(cat "$work/out")"
grep -q "hold 8 points, the whole grid of 8" "$work/out" || fail "merge output: $(cat "$work/out")"
# A folder of the previous release (theta, g, p0, ...; rungs' shear): merged under the new names,
# its point files rewritten with the same numbers, the tables those of this release's run.
cp -r "$work/one" "$work/old"
/usr/bin/python3 - "$work/old" <<'PY' || fail "could not write the old-named points"
import glob, json, sys
old = {"p0_Pa": "p0", "pressure_Pa": "pressure", "bulk_Pa": "theta", "shear_12_Pa": "g", "bulk_as_Pa": "theta_as",
       "shear_iso_as_Pa": "g_as", "bulk_over_as": "theta_over_as", "shear_12_over_as": "g_over_as",
       "modulus_scale_Pa": "modulus_scale"}
for f in glob.glob(f"{sys.argv[1]}/points/*.json"):
    d = json.load(open(f))
    d["row"] = {old.get(k, k): v for k, v in d["row"].items()}
    d["ladder"] = [{{"shear_iso": "shear", "shear_iso_error": "shear_error"}.get(k, k): v for k, v in r.items()}
                   for r in d["ladder"]]
    json.dump(d, open(f, "w"))
PY
"$granmod" sweep --merge "$work/old" >"$work/out" || fail "merge of an old folder: $(cat "$work/out")"
same_tables "$work/one" "$work/old" || fail "an old folder merged gave other points or tables"
grep -lq '"theta"\|"g_as"\|"shear_error"' "$work"/old/points/*.json && fail "old names left in the point files"
rm "$work/shards/points/mu_1_p0_1e+06_seed_2.json"
"$granmod" sweep --merge "$work/shards" >"$work/out"
[ $? -eq 1 ] || fail "merge with a missing point: not status 1"
grep -q "1 of the grid's 8 are missing: mu_1_p0_1e+06_seed_2" "$work/out" || fail "merge output: $(cat "$work/out")"
[ "$(tail -n +2 "$work/shards/sweep.csv" | wc -l)" -eq 7 ] || fail "merge did not rebuild sweep.csv from 7 points"
# --submit script: the array's batch script, one task per unit (chains with --protocol load).
"$granmod" sweep "${grid[@]}" --protocol load --submit script --sbatch-options "--partition=short --qos=x" \
  --out "$work/array" >"$work/out" || fail "--submit script failed: $(cat "$work/out")"
script="$work/array/slurm/sweep.sbatch"
grep -q "^#SBATCH --array=0-3$" "$script" || fail "not an array of 4 chains: $(cat "$script")"
grep -q "^#SBATCH --partition=short$" "$script" && grep -q "^#SBATCH --qos=x$" "$script" || fail "sbatch options lost"
grep -q -- '--shard "${SLURM_ARRAY_TASK_ID}/4"' "$script" || fail "no --shard in: $(cat "$script")"
bash -n "$script" || fail "the batch script is not valid bash"
# Each task's command, run by hand for every index, makes the whole grid.
for i in 0 1 2 3; do SLURM_ARRAY_TASK_ID=$i bash "$script" >/dev/null 2>&1 || fail "task $i of the script failed"; done
"$granmod" sweep --merge "$work/array" >"$work/out" || fail "merge of the script's tasks: $(cat "$work/out")"
# --modes: the kinematic columns in sweep.csv are `granmod modes`' own on the kept packing.
"$granmod" sweep --n 64 --mu-prep 0.3 --p0 1e5 --seeds 1 --no-ladder --modes --keep-packings --quiet \
  --out "$work/modes" >/dev/null || fail "sweep --modes failed"
kept=$work/modes/packings/mu_0.3_p0_1e+05_seed_1.json
"$granmod" modes "$kept" --count 20 --format json >"$work/modes.json" || fail "modes of the kept packing failed"
"$granmod" modes "$kept" --count 0 --tangential-turning --density-of-states --format json >"$work/peak.json" \
  || fail "the density of states of the kept packing failed"
/usr/bin/python3 - "$work/modes/sweep.csv" "$work/modes.json" "$work/modes/sweep.json" "$work/peak.json" <<'PY' \
  || fail "sweep --modes columns"
import csv, json, sys
row = next(csv.DictReader(open(sys.argv[1])))
readings = {r["law"]: r for r in json.load(open(sys.argv[2]))["readings"]}
b = readings["no-slip"]["backbone"]
assert int(row["mechanisms"]) == b["mechanisms"] and int(row["backbone_particles"]) == b["particles"]
assert float(row["mechanisms_per_particle"]) == b["mechanisms"] / b["particles"]
assert float(row["z_above_isostatic"]) == b["z"] - readings["no-slip"]["isostatic_z"]
assert int(row["negative_modes_of_20"]) == readings["no-slip"]["modes"]["negative"]
assert int(row["rollers"]) == readings["no-slip"]["mechanisms_by_class"]["rollers"]
peak = {r["law"]: r for r in json.load(open(sys.argv[4]))["readings"]}["no-slip"]["density_of_states"]["omega_star_rad_per_s"]
# The packing file's last bits move omega_max's, and so omega*'s, at the 1e-14 level.
assert (row["omega_star_rad_per_s"] == "") if peak is None else abs(float(row["omega_star_rad_per_s"]) / peak - 1) < 1e-9, row
assert json.load(open(sys.argv[3]))["settings"]["modes"] is True
PY
# The time limit: 3 x the estimate + 2 min; one gas point of 10,000 spheres is 151 s, of two
# sizes at ratio 2 1.5 x that, at ratio 3 1.6 x (capped): ceil((3 * 151 s * f + 120 s) / 60).
for case in "1 10" "2 14" "3 15"; do
  set -- $case
  sizes=(); [ "$1" = 1 ] || sizes=(--sizes two --size-ratio "$1")
  "$granmod" sweep --n 10000 --mu-prep 0 --p0 1e5 --seeds 1 "${sizes[@]}" --submit script --quiet \
    --out "$work/limit_$1" >/dev/null || fail "--submit script at size ratio $1 failed"
  grep -q "^#SBATCH --time=$2$" "$work/limit_$1/slurm/sweep.sbatch" \
    || fail "size ratio $1: $(grep -- --time "$work/limit_$1/slurm/sweep.sbatch"), not $2 minutes"
done
# Refused before any work.
expect_usage_error --shard sweep "${grid[@]}" --shard 3/3 --out "$work/bad"
expect_usage_error --shard sweep "${grid[@]}" --shard 1 --out "$work/bad"
expect_usage_error --shard sweep "${grid[@]}" --shard -1/2 --out "$work/bad"
expect_usage_error --tasks sweep "${grid[@]}" --tasks 4 --out "$work/bad"
expect_usage_error --tasks sweep "${grid[@]}" --submit script --tasks 9 --out "$work/bad"
expect_usage_error --submit sweep "${grid[@]}" --submit pbs --out "$work/bad"
expect_usage_error --shard sweep "${grid[@]}" --submit script --shard 0/2 --out "$work/bad"
expect_usage_error --time-limit sweep "${grid[@]}" --submit script --time-limit 0 --out "$work/bad"
expect_usage_error --merge sweep --merge "$work/shards" --n 10
expect_usage_error --merge sweep --merge "$work/nothing"
finish "sweep shards"
