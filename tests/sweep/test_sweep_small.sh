#!/usr/bin/env bash
# The small sweep end to end, and its table checked against what the theory says independently
# of the program: the classic Hertz-Mindlin closed form (SPEC 2) for the average-strain column.
set -uo pipefail
granmod=$1
out=$2
source "$(dirname "$0")/../cli/common.sh"
rm -rf "$out"
"$granmod" sweep --scale small --threads 2 --keep-packings --out "$out" --quiet >"$work/stdout" || fail "sweep --scale small failed"
for f in sweep.csv sweep.md ladder.csv theory_curve.csv sweep.json; do
  [ -s "$out/$f" ] || fail "$f missing or empty"
done
/usr/bin/python3 - "$out" <<'PY' || failures=$((failures + 1))
import csv, math, sys
out = sys.argv[1]
rows = list(csv.DictReader(open(f"{out}/sweep.csv")))
assert len(rows) == 16, len(rows)
assert {float(r["mu_prep"]) for r in rows} == {0, 0.1, 0.3, 1} and {r["seed"] for r in rows} == {"1", "2"}
mu, nu = 29e9, 0.2
for r in rows:
    assert r["converged"] == "true", r
    z, phi, x0, p = (float(r[k]) for k in ("Z_star", "phi", "rattler_fraction", "pressure_Pa"))
    phi_c = phi * (1 - x0)
    # SPEC 2: Theta = [Z^2 phi^2 mu^2 p / (18 pi^2 (1-nu)^2)]^(1/3) for uniform forces; the
    # exponential law multiplies K_N (so Theta) by Gamma(4/3) (SPEC 3).
    theta = math.gamma(4 / 3) * (z * z * phi_c * phi_c * mu * mu * p / (18 * math.pi ** 2 * (1 - nu) ** 2)) ** (1 / 3)
    assert abs(float(r["bulk_as_Pa"]) / theta - 1) < 1e-9, (r["bulk_as_Pa"], theta)
    g = math.gamma(4 / 3) * (5 - 4 * nu) / (5 * (2 - nu)) * (3 * z * z * phi_c * phi_c * mu * mu * p / (2 * math.pi ** 2 * (1 - nu) ** 2)) ** (1 / 3)
    assert abs(float(r["shear_iso_as_Pa"]) / g - 1) < 1e-9, (r["shear_iso_as_Pa"], g)
    assert abs(float(r["bulk_over_fl_exp"]) - float(r["bulk_Pa"]) / float(r["bulk_fl_exp_Pa"])) < 1e-12
    # Volume increments are nearly reversible (the paper's claim a), and stay below shear's.
    assert 0 <= float(r["zeta_volume"]) < 0.2, r["zeta_volume"]
# Friction lowers the coordination (SPEC 5): mean Z* falls with mu_prep at each p0.
for p0 in {r["p0_Pa"] for r in rows}:
    zs = [sum(float(r["Z_star"]) for r in rows if r["p0_Pa"] == p0 and float(r["mu_prep"]) == m) / 2 for m in (0, 0.1, 0.3, 1)]
    assert all(a > b for a, b in zip(zs, zs[1:])), (p0, zs)
ladder = list(csv.DictReader(open(f"{out}/ladder.csv")))
assert len(ladder) == 16 * 7, len(ladder)
assert all(float(r["bulk_error"]) == 0 for r in ladder if r["model"] == "nonlinear")
PY
grep -q "^| mu_prep" "$out/sweep.md" || fail "sweep.md has no table header"
# The kinematic columns of each packing (claim (e) of the notebook): modes.csv beside sweep.csv,
# one row per packing, its classes within the backbone's mechanisms and its generalised isostatic
# Z the formula 4 + (4/3) N_sliding / N of its own counts.
/usr/bin/python3 "$(dirname "$0")/../../data/paper/modes_columns.py" "$granmod" "$out" >"$work/modes" \
  || fail "modes_columns.py failed: $(cat "$work/modes")"
/usr/bin/python3 - "$out" <<'PY' || failures=$((failures + 1))
import csv, sys
rows = list(csv.DictReader(open(f"{sys.argv[1]}/modes.csv")))
assert len(rows) == 16, len(rows)
for r in rows:
    n = int(r["backbone_particles"])
    assert 0 < n <= 1000, r
    assert int(r["mechanisms"]) >= int(r["rollers"]) + int(r["extended"]) >= 0, r
    assert 0 <= int(r["negative_modes_of_20"]) <= 20, r
    assert abs(float(r["isostatic_z"]) - (4 + 4 / 3 * int(r["sliding_contacts"]) / n)) < 1e-9, r
    # omega*, where resolved, lies inside the band: below the typical frequency sqrt(mean diagonal).
    if r["omega_star_rad_per_s"]:
        assert 0 < float(r["omega_star_reduced"]) < 1, r
PY
# The moduli with the tangential turning (data/paper/turning.csv's script): unchanged where the
# preparation left no tangential force (mu_prep 0), a small change elsewhere, and the nonlinear
# probe's moduli those of ladder.csv.
/usr/bin/python3 "$(dirname "$0")/../../data/paper/turning_columns.py" "$granmod" "$out" >"$work/turning" \
  || fail "turning_columns.py failed: $(cat "$work/turning")"
/usr/bin/python3 - "$out" <<'PY' || failures=$((failures + 1))
import csv, sys
rows = list(csv.DictReader(open(f"{sys.argv[1]}/turning.csv")))
key = lambda r: (float(r["mu_prep"]), float(r["p0_Pa"]), int(r["seed"]))
ladder = {key(r): r for r in csv.DictReader(open(f"{sys.argv[1]}/ladder.csv"))
          if r["model"] == "nonlinear"}
assert len(rows) == 16, len(rows)
for r in rows:
    for modulus in ("bulk", "shear_iso"):
        change = abs(float(r[f"{modulus}_change"]))
        assert (change < 1e-9) if float(r["mu_prep"]) == 0 else (change < 1e-2), r
        nonlinear = ladder[key(r)][f"{modulus}_Pa"]
        assert abs(float(r[f"{modulus}_nonlinear_Pa"]) / float(nonlinear) - 1) < 1e-12, (r, nonlinear)
    assert float(r["lu_nonzeros"]) >= float(r["factor_nonzeros"]), r
PY
finish "sweep small"
