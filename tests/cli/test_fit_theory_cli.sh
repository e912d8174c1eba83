#!/usr/bin/env bash
# granmod fit-theory, predict --brackets and probe --ladder --brackets from the outside, on a
# synthetic sweep made with known coefficients (no noise): fit-theory recovers them, the refit
# file round-trips through predict (its moduli are the file's coefficients evaluated here, in
# Python), a constrained fit meets the average-strain moduli at Z = 22/3, and bad sweeps,
# bad refit files and predictions outside the refit's data are refused with status 2.
# Usage: test_fit_theory_cli.sh PATH/TO/granmod
set -u
granmod=$1
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

# 24 packings: Z* from 4.3 to 22/3, seeds 1 and 2, p0 5e4, 1e6, 1e7 Pa, mu_prep 0.1 and 0.3;
# scaling form bulk = Z/3 (1.1 - 0.05 (Z - 4)), shear = Z (2 + 3 r)/10 (0.3 + 0.2 (Z - 4)).
/usr/bin/python3 - "$work/sweep" <<'PY'
import json, os, sys
out = sys.argv[1]
os.makedirs(f"{out}/points")
r = 2 * 0.8 / 1.8
for k in range(24):
    z = 4.3 + (22 / 3 - 4.3) * k / 23
    seed, p0, mu = 1 + k % 2, (5e4, 1e6, 1e7)[k % 3], (0.1, 0.3)[(k // 2) % 2]
    scale = 7e7 * (1 + 0.1 * k)
    bulk = z / 3 * (1.1 - 0.05 * (z - 4))
    shear = z * (2 + 3 * r) / 10 * (0.3 + 0.2 * (z - 4))
    row = {"mu_prep": mu, "p0_Pa": p0, "seed": seed, "converged": True, "Z_star": z, "bulk_Pa": bulk * scale,
           "shear_12_Pa": shear * scale, "modulus_scale_Pa": scale, "stiffness_ratio": r}
    if k % 3 == 0:  # the previous release's names (theta, g, p0, modulus_scale) are still read
        row = {{"p0_Pa": "p0", "bulk_Pa": "theta", "shear_12_Pa": "g", "modulus_scale_Pa": "modulus_scale"}.get(key, key): value
               for key, value in row.items()}
    json.dump({"row": row}, open(f"{out}/points/point_{k:02d}.json", "w"))
row["converged"] = False
json.dump({"row": row}, open(f"{out}/points/point_99.json", "w"))
PY

"$granmod" fit-theory "$work/sweep" --form scaling --bootstrap 50 --out "$work/scaling.json" >"$work/table.txt" \
  || fail "fit-theory failed: $(cat "$work/table.txt")"
grep -q "24 packings (1 not converged, left out)" "$work/table.txt" || fail "table header: $(head -1 "$work/table.txt")"
"$granmod" fit-theory "$work/sweep" --constrained --bootstrap 0 --out "$work/paper.json" >/dev/null \
  || fail "constrained fit-theory failed"
"$granmod" fit-theory "$work/sweep" --format json --bootstrap 20 >"$work/stdout.json" || fail "fit-theory --format json failed"

z_values="4.3,5,6,7,7.333333333333333"
"$granmod" predict --z "$z_values" --p0 1e6 --brackets "$work/scaling.json" --format csv >"$work/scaling.csv" \
  || fail "predict --brackets failed"
"$granmod" predict --z "7.333333333333333" --p0 1e6 --brackets "$work/paper.json" --format csv >"$work/paper.csv" \
  || fail "predict --brackets (paper form) failed"

/usr/bin/python3 - "$work" <<'PY' || failures=$((failures + 1))
import csv, json, sys
work = sys.argv[1]
fit = json.load(open(f"{work}/scaling.json"))
assert fit["format"] == "granmod-theory-refit" and fit["version"] == 1 and fit["form"] == "scaling"
for got, want in zip(fit["bulk"]["coefficients"] + fit["shear"]["coefficients"], [1.1, -0.05, 0.3, 0.2]):
    assert abs(got - want) < 1e-9, (got, want)
assert fit["range"]["Z_star"][0] == 4.3 and abs(fit["range"]["Z_star"][1] - 22 / 3) < 1e-12
assert fit["range"]["p0"] == [5e4, 1e7] and fit["range"]["mu_prep"] == [0.1, 0.3]
assert fit["data"]["points"] == 24 and fit["data"]["excluded_not_converged"] == ["point_99"]
assert len(fit["points"]) == 24 and max(abs(p["bulk_error"]) for p in fit["points"]) < 1e-12
assert len(fit["bulk"]["low"]) == 2 and fit["bootstrap"]["replicas"] == 50
models = {m["model"]: m for m in fit["errors"]}
assert set(models) == {"paper_published", "paper_refit", "scaling_refit"}
assert models["scaling_refit"]["held_out_by_seed"]["bulk"]["worst"] < 1e-9
assert models["paper_published"]["in_sample"]["bulk"]["median"] > 0.01
assert json.load(open(f"{work}/stdout.json"))["form"] == "paper"
# predict's refit columns are the file's coefficients, evaluated here.
r = fit["stiffness_ratio"]
k0, k1 = fit["bulk"]["coefficients"]
g0, g1 = fit["shear"]["coefficients"]
rows = list(csv.DictReader(open(f"{work}/scaling.csv")))
assert len(rows) == 5
for row in rows:
    z = float(row["Z"])
    bulk, shear = z / 3 * (k0 + k1 * (z - 4)), z * (2 + 3 * r) / 10 * (g0 + g1 * (z - 4))
    assert abs(float(row["bulk_refit_normalised"]) / bulk - 1) < 1e-12, row
    assert abs(float(row["shear_iso_refit_normalised"]) / shear - 1) < 1e-12, row
    scale = float(row["bulk_average_strain_Pa"]) / float(row["bulk_average_strain_normalised"])
    assert abs(float(row["bulk_refit_Pa"]) / (bulk * scale) - 1) < 1e-12, row
# Constrained: the average-strain moduli at Z = 22/3, Z/3 and Z (2 + 3 r) / 10.
row = list(csv.DictReader(open(f"{work}/paper.csv")))[0]
z = 22 / 3
assert abs(float(row["bulk_refit_normalised"]) / (z / 3) - 1) < 1e-12, row
assert abs(float(row["shear_iso_refit_normalised"]) / (z * (2 + 3 * r) / 10) - 1) < 1e-12, row
PY

# Outside the refit's data: refused, or with --extrapolate a warning.
expect_usage_error "Z* = 4 is outside the refit's data" predict --z 4 --brackets "$work/scaling.json"
expect_usage_error "p0 = 1e+08 Pa is outside" predict --z 5 --p0 1e8 --brackets "$work/scaling.json"
expect_usage_error "K_T/K_N" predict --z 5 --p0 1e6 --poisson 0.3 --brackets "$work/scaling.json"
"$granmod" predict --z 4 --p0 1e6 --brackets "$work/scaling.json" --extrapolate --format csv >/dev/null 2>"$work/err" \
  || fail "predict --extrapolate with a refit failed"
grep -q "refit: Z\* = 4 is outside" "$work/err" || fail "no refit warning: $(cat "$work/err")"

# Three packings: enough for the scaling form, which is then fitted alone; the paper form is refused.
mkdir -p "$work/three/points" && cp "$work"/sweep/points/point_0[012].json "$work/three/points/"
"$granmod" fit-theory "$work/three" --form scaling --bootstrap 0 >"$work/three.txt" || fail "fit-theory on 3 packings failed"
grep -q "paper_refit not fitted: refit: 3 distinct Z\* for 5 coefficients" "$work/three.txt" \
  || fail "no 'not fitted' line: $(cat "$work/three.txt")"
expect_usage_error "3 distinct Z* for 5" fit-theory "$work/three" --bootstrap 0

# Bad refit files and sweeps.
echo '{"format": "granmod-theory-refit", "version": 1, "form": "paper"}' >"$work/short.json"
expect_usage_error "has no field 'stiffness_ratio'" predict --z 5 --brackets "$work/short.json"
/usr/bin/python3 -c "
import json, sys; d = json.load(open('$work/scaling.json')); d['bulk']['coefficients'] = [1.0]
json.dump(d, open('$work/three.json', 'w'))"
expect_usage_error "bulk coefficients: 2 expected, got 1" predict --z 5 --brackets "$work/three.json"
echo '[1, 2]' >"$work/array.json"
expect_usage_error "is not a granmod-theory-refit file" predict --z 5 --brackets "$work/array.json"
expect_usage_error "cannot read" predict --z 5 --brackets "$work/missing.json"
expect_usage_error "--ladder" probe "$work/missing.json" --brackets "$work/scaling.json"
expect_usage_error "is not a folder" fit-theory "$work/none"
mkdir -p "$work/empty/points"
expect_usage_error "holds no converged point" fit-theory "$work/empty"
expect_usage_error "has no points/ folder" fit-theory "$work"
mkdir -p "$work/broken/points" && echo '{"row": {"Z_star": 5}}' >"$work/broken/points/a.json"
expect_usage_error "has no number 'modulus_scale_Pa'" fit-theory "$work/broken"
expect_usage_error "--form" fit-theory "$work/sweep" --form cubic
expect_usage_error "--bootstrap" fit-theory "$work/sweep" --bootstrap -3
[ -e "$work/out.json" ] && fail "a refused fit-theory wrote its output"

finish fit_theory
