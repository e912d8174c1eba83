#!/usr/bin/env bash
# granmod fit-forces from the outside: bad files give status 2 and one line; a gamma sample in
# CSV and in a LAMMPS dump local file gives the JSON keys of the contract and picks gamma.
# Usage: test_fit_forces_cli.sh PATH/TO/granmod
set -u
granmod=$1
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

printf 'force,id\n0.5,1\nabc,2\n' >"$work/word.csv"
printf 'id,force\n1,0.5\n2,-0.1\n' >"$work/negative.csv"
printf 'id,force\n' >"$work/empty.csv"
printf 'force\n0.5\n0.5\n' >"$work/equal.csv"
printf 'id,force\n1,0.5\n2,0.7\n' >"$work/ok.csv"
expect_usage_error "cannot read" fit-forces "$work/missing.csv"
expect_usage_error ":3:" fit-forces "$work/word.csv"
expect_usage_error "negative" fit-forces "$work/negative.csv" --column force
expect_usage_error "no data rows" fit-forces "$work/empty.csv"
expect_usage_error "all equal" fit-forces "$work/equal.csv"
expect_usage_error "--column" fit-forces "$work/ok.csv" --column pressure
expect_usage_error "--column" fit-forces "$work/ok.csv" --column 3
expect_usage_error "--models" fit-forces "$work/ok.csv" --models gamma,pareto
expect_usage_error "--bootstrap" fit-forces "$work/ok.csv" --bootstrap -1
expect_usage_error "--format" fit-forces "$work/ok.csv" --format xml
expect_usage_error "no folder $work/missing" fit-forces "$work/ok.csv" --histogram "$work/missing/h.csv"

/usr/bin/python3 - "$work" <<'PY'
import random, sys
work = sys.argv[1]
rng = random.Random(11)
forces = [rng.gammavariate(3.0, 2e-3) for _ in range(5000)]
with open(f"{work}/gamma.csv", "w") as out:
    out.write("# a comment line\ncontact force_N\n")
    for i, f in enumerate(forces):
        out.write(f"{i} {f!r}\n")
with open(f"{work}/dump.local", "w") as out:
    for step, values in ((0, [1.0] * 10), (1000, forces)):
        out.write(f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ENTRIES\n{len(values)}\n")
        out.write("ITEM: BOX BOUNDS pp pp pp\n0 1\n0 1\n0 1\nITEM: ENTRIES c_1[1] c_1[2]\n")
        for f in values:
            out.write(f"1e-4 {f!r}\n")
PY

"$granmod" fit-forces "$work/gamma.csv" --column force_N --format json --bootstrap 20 --seed 3 --histogram "$work/h.csv" >"$work/a.json" \
  || fail "fit-forces on a whitespace file failed"
"$granmod" fit-forces "$work/dump.local" --column c_1[2] --format json --bootstrap 20 --seed 3 >"$work/b.json" \
  || fail "fit-forces on a dump local file failed"
"$granmod" fit-forces "$work/gamma.csv" --column 2 >/dev/null || fail "--column by index failed"

/usr/bin/python3 - "$work" <<'PY' || failures=$((failures + 1))
import csv, json, math, sys
work = sys.argv[1]
a = json.load(open(f"{work}/a.json"))
b = json.load(open(f"{work}/b.json"))
for key in ("n", "mean", "models", "best", "tail", "stiffness_factor"):
    assert key in a, key
assert a["n"] == 5000 and b["n"] == 5000, (a["n"], b["n"])
assert a["file_format"] == "whitespace" and b["file_format"] == "lammps-dump-local"
assert a["column"] == "force_N" and b["column"] == "c_1[2]"
assert a["best"] == "gamma", a["best"]
assert [m["name"] for m in a["models"]] == ["exponential", "gamma", "weibull", "lognormal", "mueth"]
for m in a["models"]:
    for key in ("params", "loglik", "aic", "bic", "ks", "ci"):
        assert key in m, key
    assert set(m["ks"]) == {"statistic", "p_value"}
gamma = a["models"][1]
low, high = gamma["ci"]["shape"]
assert low < gamma["params"]["shape"] < high
assert abs(gamma["params"]["shape"] - 3.0) < 0.3
assert set(a["tail"]) == {"beta", "stderr", "f_min", "n"}
assert set(a["stiffness_factor"]) == {"sample", "best_model", "exponential"}
assert abs(a["stiffness_factor"]["exponential"] - math.gamma(4 / 3)) < 1e-15
# Same forces, same seed: the same numbers whichever file format carried them.
assert a["models"] == b["models"], "CSV and dump local results differ"
rows = list(csv.DictReader(open(f"{work}/h.csv")))
assert {r["binning"] for r in rows} == {"linear", "log"}
area = sum(float(r["density"]) * (float(r["right"]) - float(r["left"])) for r in rows if r["binning"] == "linear")
assert abs(area - 1) < 1e-12, area
PY
# What pandas reads, granmod reads: a quoted field with a comma, "" inside quotes, a UTF-8
# byte-order mark before the header; and standard input as "-".
printf '\xEF\xBB\xBFname,force\n"a,b",0.5\nc,0.7\n"d""e",0.2\nf,0.4\ng,0.6\n' >"$work/quoted.csv"
out=$("$granmod" fit-forces "$work/quoted.csv" --column force --models exponential 2>&1) \
  || fail "quoted CSV: status $? ($out)"
case "$out" in *"n = 5 positive forces, mean 0.48"*) ;; *) fail "quoted CSV: not 5 forces of mean 0.48: $out" ;; esac
out=$("$granmod" fit-forces - --models exponential <"$work/quoted.csv" 2>&1) || fail "standard input: status $?"
case "$out" in *"n = 5 positive forces"*) ;; *) fail "standard input: $out" ;; esac
# The column a dump local's forces are in: LAMMPS names them after its computes. With the ids
# first (property/local patom1 patom2, then pair/local force p1 p2 p3) the default is the
# force, by its name or by import --contacts' layout; a column of whole numbers is refused.
/usr/bin/python3 - "$work" <<'PY'
import random, sys
work = sys.argv[1]
rng = random.Random(4)
forces = [rng.expovariate(1.0) for _ in range(400)]
for name, header in (("named", "c_ids[1] c_ids[2] c_forces[1] c_forces[2] c_forces[3] c_forces[4]"),
                     ("layout", "c_1[1] c_1[2] c_2[1] c_2[2] c_2[3] c_2[4]"),
                     ("ids_only", "c_1[1] c_1[2] c_2")):
    with open(f"{work}/{name}.local", "w") as out:
        out.write(f"ITEM: TIMESTEP\n0\nITEM: NUMBER OF ENTRIES\n{len(forces)}\n")
        out.write(f"ITEM: BOX BOUNDS pp pp pp\n0 1\n0 1\n0 1\nITEM: ENTRIES {header}\n")
        for k, f in enumerate(forces):
            extra = f" {f!r} 0.1 0.2 0.3" if name != "ids_only" else f" {k % 7}"
            out.write(f"{k + 1} {k + 2}{extra}\n")
with open(f"{work}/expected_mean", "w") as out:
    out.write(repr(sum(forces) / len(forces)))
PY
for name in named layout; do
  "$granmod" fit-forces "$work/$name.local" --bootstrap 0 --format json >"$work/$name.json" \
    || fail "fit-forces on a dump local with ids first ($name) failed"
  /usr/bin/python3 -c "
import json
d = json.load(open('$work/$name.json')); mean = float(open('$work/expected_mean').read())
assert d['column'] in ('c_forces[1]', 'c_2[1]'), d['column']
assert abs(d['mean'] / mean - 1) < 1e-12, (d['mean'], mean)
assert 0 < d['stiffness_factor']['best_model'] <= 1
" || fail "fit-forces $name.local: not the force column"
done
expect_usage_error "whole numbers" fit-forces "$work/ids_only.local"
expect_usage_error "whole numbers" fit-forces "$work/named.local" --column 'c_ids[1]'

# Forces equal to 1e-8: every family's fit is reported out of range, none is best, and no
# factor printed is outside (0, 1].
/usr/bin/python3 -c "
import random; r = random.Random(5)
print('force'); [print(1 + 1e-8 * r.gauss(0, 1)) for _ in range(500)]" >"$work/equal8.csv"
"$granmod" fit-forces "$work/equal8.csv" --bootstrap 0 --format json >"$work/equal8.json" 2>/dev/null \
  || fail "fit-forces on forces of 1 +- 1e-8 failed"
/usr/bin/python3 -c "
import json
d = json.load(open('$work/equal8.json'))
assert d['best'] is None and d['stiffness_factor']['best_model'] is None, d['best']
assert all(m['outside_range'] for m in d['models'])
assert all(0 < m['stiffness_factor'] <= 1 for m in d['models'])
assert abs(d['stiffness_factor']['sample'] - 1) < 1e-15
" || fail "fit-forces of nearly equal forces chose a best model"
echo "fit-forces CLI checks: $failures failed"
[ "$failures" -eq 0 ]
