#!/usr/bin/env bash
# A killed sweep resumes where it stopped and loses no finished point; points made with other
# settings are refused rather than mixed.
set -uo pipefail
granmod=$1
source "$(dirname "$0")/../cli/common.sh"
# The point files of folders A and B are the same but for wall times, and there are COUNT.
same_points() {
  /usr/bin/python3 - "$1" "$2" "$3" <<'PY'
import glob, json, os, sys
def strip(d):  # what depends on the machine: wall times
    if isinstance(d, dict): return {k: strip(v) for k, v in d.items() if "second" not in k}
    if isinstance(d, list): return [strip(v) for v in d]
    return d
a = sorted(glob.glob(os.path.join(sys.argv[1], "points", "*.json")))
assert len(a) == int(sys.argv[3]), a
for f in a:
    assert strip(json.load(open(f))) == strip(json.load(open(f.replace(sys.argv[1], sys.argv[2])))), f
PY
}
grid=(--n 64 --mu-prep 0.3 --p0 1e5,1e6 --seeds 1 --no-ladder --quiet)
"$granmod" sweep "${grid[@]}" --out "$work/s" >/dev/null || fail "first sweep failed"
points=("$work"/s/points/*.json)
[ ${#points[@]} -eq 2 ] || fail "expected 2 point files, found ${#points[@]}"
first=$(ls "$work"/s/points/*p0_1e+05*.json)
before=$(stat -c '%i %Y' "$first"; md5sum <"$first")
# Lose one point (as a kill between points would) and leave a stale temporary file behind.
rm "$(ls "$work"/s/points/*p0_1e+06*.json)"
echo "half" >"$first.tmp.999"
"$granmod" sweep "${grid[@]}" --out "$work/s" >"$work/out" || fail "resumed sweep failed"
grep -q "2 points (1 already done, 1 computed here)" "$work/out" || fail "resume did not reuse the finished point: $(cat "$work/out")"
[ "$(stat -c '%i %Y' "$first"; md5sum <"$first")" = "$before" ] || fail "the finished point was rewritten"
[ ! -e "$first.tmp.999" ] || fail "the stale temporary file was not removed"
[ "$(tail -n +2 "$work/s/sweep.csv" | wc -l)" -eq 2 ] || fail "sweep.csv does not list both points"
# A call on part of the grid rebuilds the tables from every point of the folder.
"$granmod" sweep --n 64 --mu-prep 0.3 --p0 1e5 --seeds 1 --no-ladder --quiet --out "$work/s" >"$work/out" || fail "sub-grid sweep failed"
[ "$(tail -n +2 "$work/s/sweep.csv" | wc -l)" -eq 2 ] || fail "a sub-grid call dropped points from sweep.csv"
grep -q "hold 2 points" "$work/out" || fail "sub-grid output: $(cat "$work/out")"
# A kill mid-point leaves no point file: SIGKILL during the second run, then resume.
rm "$(ls "$work"/s/points/*p0_1e+06*.json)"
timeout -s KILL 0.3 "$granmod" sweep "${grid[@]}" --out "$work/s" >/dev/null 2>&1
for f in "$work"/s/points/*.json; do
  /usr/bin/python3 -c "import json, sys; json.load(open(sys.argv[1]))" "$f" || fail "$f is not whole JSON after a kill"
done
"$granmod" sweep "${grid[@]}" --out "$work/s" >"$work/out" || fail "sweep after a kill failed"
[ "$(ls "$work"/s/points/*.json | wc -l)" -eq 2 ] || fail "the killed point was not redone"
# Other settings: refused, nothing lost.
expect_usage_error "other settings" sweep --n 80 --mu-prep 0.3 --p0 1e5 --seeds 1 --no-ladder --quiet --out "$work/s"
[ "$(stat -c '%i %Y' "$first"; md5sum <"$first")" = "$before" ] || fail "a refused sweep touched a point"
# Points in parallel: --jobs 2 writes the same point files as one job (timings aside).
grid2=(--n 64 --mu-prep 0.3,1 --p0 1e5,1e6 --seeds 1 --no-ladder --quiet)
"$granmod" sweep "${grid2[@]}" --out "$work/one" >/dev/null || fail "sweep --jobs 1 failed"
"$granmod" sweep "${grid2[@]}" --jobs 2 --out "$work/two" >/dev/null 2>&1 || fail "sweep --jobs 2 failed"
same_points "$work/one" "$work/two" 4 || fail "--jobs 2 gave other points than --jobs 1"
# --protocol load: each higher p0 loaded from the packing below it (its provenance says so, and
# the row); a chain resumed after losing its last point, or after losing a packing, writes the
# same points as the whole run; a gas folder refuses load points (other settings).
grid3=(--n 64 --mu-prep 0,0.3 --p0 1e4,1e5,1e6 --seeds 1 --no-ladder --quiet --protocol load)
"$granmod" sweep "${grid3[@]}" --jobs 2 --out "$work/load" >/dev/null 2>&1 || fail "sweep --protocol load failed"
cp -r "$work/load" "$work/load_whole"
rm "$(ls "$work"/load/points/mu_0_p0_1e+06*.json)" "$(ls "$work"/load/packings/mu_0.3_p0_1e+05*.json)"
"$granmod" sweep "${grid3[@]}" --out "$work/load" >"$work/out" || fail "resumed load sweep failed"
same_points "$work/load_whole" "$work/load" 6 || fail "a resumed load chain gave other points"
/usr/bin/python3 - "$work/load" <<'PY' || fail "the load sweep's protocols are not what was run"
import csv, glob, json, os, sys
rows = {(float(r["mu_prep"]), float(r["p0_Pa"])): r["protocol"] for r in csv.DictReader(open(os.path.join(sys.argv[1], "sweep.csv")))}
for mu in (0.0, 0.3):
    assert rows[(mu, 1e4)] == "gas", rows
    for p, below in ((1e5, 1e4), (1e6, 1e5)):
        words = rows[(mu, p)].split()
        assert words[:2] == ["from", "p0"] and float(words[2]) == below and words[3] == "Pa", rows
for p in glob.glob(os.path.join(sys.argv[1], "packings", "*.json")):
    provenance = json.load(open(p))["provenance"]
    want = "gas" if "p0_10000_" in p else "from p0 "
    assert provenance["protocol"].startswith(want), (p, provenance)
PY
expect_usage_error "other settings" sweep --n 64 --mu-prep 0.3 --p0 1e5 --seeds 1 --no-ladder --quiet --protocol load --out "$work/s"
expect_usage_error --protocol sweep --protocol lab --out "$work/t"
expect_usage_error --jobs sweep "${grid2[@]}" --jobs 0 --out "$work/t"
expect_usage_error --mu-prep sweep --mu-prep -1 --out "$work/t"
expect_usage_error --scale sweep --scale huge --out "$work/t"
expect_usage_error --out sweep --scale small
finish "sweep resume"
