#!/usr/bin/env bash
# granmod pack and advance from the outside: bad input gives status 2 and one line; a small
# packing is written, is plain JSON with the documented columns, and advances.
# Usage: test_pack_cli.sh PATH/TO/granmod
set -u
granmod=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

expect_usage_error() {  # WORD COMMAND ARGS...
  local word=$1; shift
  local out err status
  out=$("$granmod" "$@" 2>"$work/err"); status=$?
  err=$(cat "$work/err")
  [ "$status" -eq 2 ] || fail "$*: status $status, expected 2 ($err)"
  [ -z "$out" ] || fail "$*: stdout not empty"
  [ "$(printf '%s\n' "$err" | wc -l)" -eq 1 ] || fail "$*: stderr is not one line: $err"
  case "$err" in *"$word"*) ;; *) fail "$*: stderr does not name '$word': $err" ;; esac
}

expect_usage_error --n pack --n 1 --mu-prep 0.3 --out "$work/x.json"
expect_usage_error --mu-prep pack --n 100 --mu-prep -1 --out "$work/x.json"
expect_usage_error --mu-prep pack --n 100 --out "$work/x.json"
expect_usage_error --out pack --n 100 --mu-prep 0.3
expect_usage_error --p0 pack --n 100 --p0 0 --mu-prep 0.3 --out "$work/x.json"
expect_usage_error --phi0 pack --n 100 --mu-prep 0.3 --phi0 0.7 --out "$work/x.json"
expect_usage_error "cannot open" advance "$work/missing.json" --steps 10
expect_usage_error --steps advance "$work/missing.json"

"$granmod" pack --n 200 --p0 1e5 --mu-prep 0.5 --seed 2 --out "$work/p.json" --format json >"$work/pack.json" \
  || fail "pack did not converge or failed"
"$granmod" advance "$work/p.json" --steps 50 --format json --out "$work/q.json" >"$work/advance.json" || fail "advance failed"

/usr/bin/python3 - "$work" <<'PY' || failures=$((failures + 1))
import json, sys
work = sys.argv[1]
summary = json.load(open(f"{work}/pack.json"))
for key in ("phi", "Z", "Z_star", "rattler_fraction", "pressure", "deviatoric_over_p", "unbalanced_force_ratio",
            "steps", "force_evaluations", "wall_seconds", "seed", "parameters"):
    assert key in summary, key
assert summary["converged"] and abs(summary["pressure"] / 1e5 - 1) <= 1e-3
packing = json.load(open(f"{work}/p.json"))
assert packing["format"] == "granmod-packing" and packing["version"] == 1
particles, contacts = packing["particles"], packing["contacts"]
assert len(particles["x"]) == 200 and set(particles) >= {"x", "y", "z", "radius", "vx", "wx"}
n = len(contacts["first"])
assert n == summary["contacts"] and all(len(v) == n for v in contacts.values())
# Stress from the file alone, as a user would compute it: sigma = (1/V) sum f (x) l.
volume = packing["cell"]["volume"]
p = sum(contacts[f"force_{a}"][c] * contacts[f"branch_{a}"][c] for c in range(n) for a in "xyz") / (3 * volume)
assert abs(p / summary["pressure"] - 1) < 1e-9, (p, summary["pressure"])
advanced = json.load(open(f"{work}/advance.json"))
assert advanced["particle_steps_per_second"] > 0 and advanced["steps"] == 50
assert json.load(open(f"{work}/q.json"))["provenance"]["command"] == "advance"
PY
echo "pack CLI checks: $failures failed"
[ "$failures" -eq 0 ]
