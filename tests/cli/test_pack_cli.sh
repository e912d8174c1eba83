#!/usr/bin/env bash
# granmod pack and advance from the outside: bad input gives status 2 and one line; a small
# packing is written, is plain JSON with the documented columns, and advances.
# Usage: test_pack_cli.sh PATH/TO/granmod
set -u
granmod=$1
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

expect_usage_error --n pack --n 1 --mu-prep 0.3 --out "$work/x.json"
expect_usage_error "[14, 1e+08]" pack --n 12 --mu-prep 0.3 --out "$work/x.json"
expect_usage_error --mu-prep pack --n 100 --mu-prep -1 --out "$work/x.json"
expect_usage_error --mu-prep pack --n 100 --out "$work/x.json"
expect_usage_error --out pack --n 100 --mu-prep 0.3
expect_usage_error --p0 pack --n 100 --p0 0 --mu-prep 0.3 --out "$work/x.json"
expect_usage_error "blow-up limit" pack --n 100 --p0 1e9 --mu-prep 0.3 --out "$work/x.json"
expect_usage_error --phi0 pack --n 100 --mu-prep 0.3 --phi0 0.7 --out "$work/x.json"
expect_usage_error "cannot read" advance "$work/missing.json" --steps 10
expect_usage_error --steps advance "$work/missing.json"
# An output that could not be written at the end is refused before any work is done.
expect_usage_error "no folder $work/missing" pack --n 100 --mu-prep 0.3 --out "$work/missing/x.json"
expect_usage_error "is a folder" pack --n 100 --mu-prep 0.3 --out "$work"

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
# A blow-up (a time step a thousand times too large) stops with one line naming the contact or
# the runaway particle and saves the last good state, springs included.
cp "$work/p.json" "$work/boom.json"
"$granmod" advance "$work/boom.json" --steps 100 --dt 2e-5 >/dev/null 2>"$work/boom.err" && fail "advance did not stop"
[ "$(wc -l <"$work/boom.err")" -eq 1 ] && grep -Eq "contact \(|runaway kinetic energy: particle [0-9]+" "$work/boom.err" || fail "blow-up message: $(cat "$work/boom.err")"
/usr/bin/python3 -c "import json, sys; d = json.load(open(sys.argv[1])); assert d['contacts']['first']" \
  "$work/boom.json.last-good.json" || fail "no last good state with contacts"

# probe: the JSON contract of issue 5, on the packing just made.
"$granmod" probe "$work/p.json" --mode volume --format json >"$work/probe.json" || fail "probe failed"
expect_usage_error --mode probe "$work/p.json" --mode twist
expect_usage_error --strain probe "$work/p.json" --strain 0
/usr/bin/python3 - "$work/probe.json" <<'PY' || failures=$((failures + 1))
import json, sys
r = json.load(open(sys.argv[1]))
for key in ("modulus", "mode", "strain", "stress", "zeta", "chi", "contacts", "steps", "seconds"):
    assert key in r, key
assert set(r["stress"]) == {"R", "F", "B"} and all(len(m) == 3 for m in r["stress"].values())
assert set(r["zeta"]) >= {"mean_ratio", "ratio_of_sums"} and set(r["chi"]) >= {"mean_ratio", "ratio_of_sums"}
assert set(r["contacts"]) >= {"reference", "left_out", "gained", "lost"}
# The modulus is the stress change over the strain, read back from the reported tensors.
f, r0 = r["stress"]["F"], r["stress"]["R"]
assert abs(sum(f[a][a] - r0[a][a] for a in range(3)) / 3 / r["strain"] / r["modulus"] - 1) < 1e-9
assert r["modulus"] > 0 and r["converged"] and r["bulk"] == r["modulus"]
PY
# Each contact's ratios: their mean is the probe's zeta and chi (mean of ratios), the empty
# cells are the contacts left out, every row a matched contact.
"$granmod" probe "$work/p.json" --mode shear --contact-ratios "$work/ratios.csv" --format json >"$work/shear.json" \
  || fail "probe --contact-ratios failed"
expect_usage_error --contact-ratios probe "$work/p.json" --linear --contact-ratios "$work/no.csv"
/usr/bin/python3 - "$work/shear.json" "$work/ratios.csv" <<'PY' || failures=$((failures + 1))
import csv, json, math, sys
r = json.load(open(sys.argv[1]))
rows = list(csv.DictReader(open(sys.argv[2])))
assert len(rows) == r["contacts"]["matched"], (len(rows), r["contacts"])
for measure, column in (("zeta", "zeta_ratio"), ("chi", "chi_ratio")):
    values = [float(row[column]) for row in rows if row[column]]
    assert len(rows) - len(values) == r[measure]["left_out"], measure
    assert abs(math.fsum(values) / len(values) / r[measure]["mean_ratio"] - 1) < 1e-12, measure
assert all(int(row["first_id"]) < int(row["second_id"]) for row in rows)
assert r["shear_12"] == r["modulus"]
PY

"$granmod" probe "$work/p.json" --linear --format json >"$work/linear.json" || fail "probe --linear failed"
/usr/bin/python3 - "$work/linear.json" "$work/probe.json" <<'PY' || failures=$((failures + 1))
import json, sys
linear, probe = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
c = linear["stiffness_voigt"]
assert len(c) == 6 and all(len(row) == 6 for row in c)
# Cauchy-stress moduli of a prestressed state are symmetric only up to O(q) terms (q/p ~ 1e-3
# here) and the floppy modes' rounding: allow 1e-5 of the bulk modulus.
assert all(abs(c[a][b] - c[b][a]) <= 1e-5 * linear["bulk"] for a in range(6) for b in range(6)), "tensor not symmetric"
bulk = (c[0][0] + c[1][1] + c[2][2] + 2 * (c[0][1] + c[0][2] + c[1][2])) / 9
assert abs(bulk / linear["bulk"] - 1) < 1e-12
# The nonlinear probe (secant, 1 % stress change) and the linear response agree to a few %.
assert abs(probe["modulus"] / linear["bulk"] - 1) < 0.05, (probe["modulus"], linear["bulk"])
for key in ("floppy_modes", "condition_estimate", "degrees_of_freedom", "solver", "negative_modes_excited",
            "factor_nonzeros", "factor_flops", "peak_memory_bytes", "iterations"):
    assert key in linear and linear[key] is not None, key
assert linear["solver"].startswith("automatic: MINRES") and "Z* is within 1" in linear["solver"], linear["solver"]
assert linear["residual"] <= 1e-10 and linear["unstable"] is False and linear["warnings"] == []
assert set(linear["stage_seconds"]) == {"assemble", "order", "factor", "solve"}
assert all(v >= 0 for v in linear["stage_seconds"].values())
PY

# The other two solvers give the same tensor (LDL^T exactly, CG to its residual 1e-6).
for solver in ldlt cg; do
  "$granmod" probe "$work/p.json" --linear --solver $solver --format json >"$work/linear_$solver.json" \
    || fail "probe --linear --solver $solver failed"
done
/usr/bin/python3 - "$work/linear.json" "$work/linear_ldlt.json" "$work/linear_cg.json" <<'PY' || failures=$((failures + 1))
import json, sys
fast, ldlt, cg = (json.load(open(f)) for f in sys.argv[1:4])
assert abs(fast["bulk"] / ldlt["bulk"] - 1) < 1e-9 and abs(fast["shear_iso"] / ldlt["shear_iso"] - 1) < 1e-9
assert abs(fast["bulk"] / cg["bulk"] - 1) < 1e-6 and abs(fast["shear_iso"] / cg["shear_iso"] - 1) < 1e-6
assert ldlt["negative_modes"] is not None and fast["negative_modes"] is None
assert cg["floppy_modes"] is None and cg["factor_nonzeros"] is None
PY

"$granmod" probe "$work/p.json" --ladder --quiet --format json >"$work/ladder.json" || fail "probe --ladder failed"
"$granmod" probe "$work/p.json" --mode tensor --format json >"$work/tensor.json" || fail "probe --mode tensor failed"
/usr/bin/python3 - "$work/ladder.json" "$work/tensor.json" "$work/linear.json" <<'PY' || failures=$((failures + 1))
import json, sys
ladder, tensor, linear = (json.load(open(f)) for f in sys.argv[1:4])
names = [r["model"] for r in ladder["ladder"]]
assert names == ["theory_exponential", "theory_fitted", "affine", "local_particle", "local_pair",
                 "linear_response", "nonlinear"], names
for r in ladder["ladder"]:
    assert set(r) == {"model", "bulk", "shear_iso", "seconds", "relative_error"}, r
    assert set(r["relative_error"]) == {"bulk", "shear_iso"}
    # Each error is this rung against the last one, recomputed from the printed moduli.
    ref = ladder["ladder"][-1]
    for k in ("bulk", "shear_iso"):
        assert abs((r[k] / ref[k] - 1) - r["relative_error"][k]) < 1e-12
# The ladder's linear rung is the linear response of the same file.
assert abs(ladder["ladder"][5]["bulk"] / linear["bulk"] - 1) < 1e-6
# The tensor probe's bulk modulus is its Voigt average, read back from its own tensor.
c = tensor["stiffness_voigt"]
assert abs((c[0][0] + c[1][1] + c[2][2] + 2 * (c[0][1] + c[0][2] + c[1][2])) / 9 / tensor["bulk"] - 1) < 1e-12
assert tensor["converged"] and len(tensor["strain"]) == 6
PY
expect_usage_error "--linear and --ladder" probe "$work/p.json" --linear --ladder
expect_usage_error "--modes" probe "$work/p.json" --linear --modes
# --ladder --modes: the ladder's report carries granmod modes' own counts.
"$granmod" probe "$work/p.json" --ladder --modes --quiet --format json >"$work/ladder_modes.json" \
  || fail "probe --ladder --modes failed"
"$granmod" modes "$work/p.json" --count 20 --format json >"$work/modes.json" || fail "modes failed"
/usr/bin/python3 - "$work/ladder_modes.json" "$work/modes.json" <<'PY' || failures=$((failures + 1))
import json, sys
kinematics = json.load(open(sys.argv[1]))["kinematics"]
no_slip = {r["law"]: r for r in json.load(open(sys.argv[2]))["readings"]}["no-slip"]
assert kinematics["mechanisms"] == no_slip["backbone"]["mechanisms"], kinematics
assert kinematics["isostatic_z"] == no_slip["isostatic_z"]
assert kinematics["negative_modes_of_20"] == no_slip["modes"]["negative"]
PY
expect_usage_error --solver probe "$work/p.json" --linear --solver qr

# export-lammps: a data file with every atom and an input script; when LAMMPS is installed, its
# pressure at step 0 must equal ours (same law, same material, same state).
"$granmod" export-lammps "$work/p.json" --out "$work/lammps" --dt 2e-8 --steps 1 >/dev/null || fail "export-lammps failed"
[ "$(awk '/^Atoms/{a=1; next} /^Velocities/{a=0} a && NF==7' "$work/lammps/packing.data" | wc -l)" -eq 200 ] \
  || fail "packing.data does not list 200 atoms"
grep -q "^pair_style granular" "$work/lammps/in.granmod" || fail "in.granmod has no pair_style granular"
# packing.dump, imported back: the state's pressure to round-off (the same spheres, rotated into LAMMPS's frame).
"$granmod" import "$work/lammps/packing.dump" --friction 0.3 --out "$work/from_dump.json" --format json \
  >"$work/from_dump.out" || fail "import of export-lammps's packing.dump: status $?"
/usr/bin/python3 - "$work" <<'PY' || fail "packing.dump: not the packing's state"
import json, sys
work = sys.argv[1]
back, made = json.load(open(f"{work}/from_dump.out")), json.load(open(f"{work}/pack.json"))
assert back["format"] == "LAMMPS dump" and back["units"] == "si", back
assert abs(back["as_read"]["pressure"] / made["pressure"] - 1) < 1e-9, (back["as_read"]["pressure"], made["pressure"])
assert back["as_read"]["Z"] == made["Z"], (back["as_read"]["Z"], made["Z"])
PY
expect_usage_error --style export-lammps "$work/p.json" --out "$work/l2" --style hooke
expect_usage_error "cannot create the folder" export-lammps "$work/p.json" --out "$work/p.json"
expect_usage_error "no folder $work/missing" advance "$work/p.json" --steps 10 --out "$work/missing/q.json"
if command -v lmp >/dev/null 2>&1; then
  lammps_p=$(cd "$work/lammps" && lmp -in in.granmod -log none 2>/dev/null | awk '$1 == "0" && NF == 4 {print $4}')
  echo "LAMMPS pressure at step 0: $lammps_p Pa"
  # LAMMPS reads the dump export-lammps wrote of the same state: every atom, in the box.
  printf 'units si\natom_style sphere\nboundary p p p\nread_data packing.data\nread_dump packing.dump 0 x y z vx vy vz box yes replace yes\nprint "read back $(atoms)"\n' \
    >"$work/lammps/in.read_dump"
  (cd "$work/lammps" && lmp -in in.read_dump -log none 2>&1) | grep -q "^read back 200$" || fail "LAMMPS's read_dump of packing.dump"
  ours=$(/usr/bin/python3 -c "import json; print(json.load(open('$work/pack.json'))['pressure'])")
  /usr/bin/python3 -c "import sys; a, b = float('$lammps_p'), float('$ours'); sys.exit(0 if abs(a / b - 1) < 1e-6 else 1)" \
    || fail "LAMMPS pressure at step 0 ($lammps_p) differs from granmod's ($ours)"
else
  echo "note: lmp not installed, LAMMPS cross-check skipped"
fi
# Progress in a batch log: lines with --progress when stderr is a file, nothing without it.
"$granmod" pack --n 100 --p0 1e5 --mu-prep 0.3 --out "$work/log.json" --progress >/dev/null 2>"$work/progress.log" \
  || fail "pack --progress failed"
grep -q "steps/s$" "$work/progress.log" || fail "pack --progress wrote no whole progress line: $(cat "$work/progress.log")"
grep -q $'\r' "$work/progress.log" && fail "pack --progress rewrote a line in a log"
"$granmod" pack --n 100 --p0 1e5 --mu-prep 0.3 --out "$work/log.json" >/dev/null 2>"$work/quiet.log" || fail "pack failed"
[ ! -s "$work/quiet.log" ] || fail "pack without --progress wrote to a log: $(cat "$work/quiet.log")"
echo "pack CLI checks: $failures failed"
[ "$failures" -eq 0 ]
