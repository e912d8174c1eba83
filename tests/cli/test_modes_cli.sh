#!/usr/bin/env bash
# granmod modes from the outside: on small made packings (frictional and frictionless) its
# counts equal an independent dense reference written here from SPEC 10 (numpy's SVD rank of
# the rigidity matrix read from the packing file, the backbone by iterative removal, sliding at
# the Coulomb limit), and its lowest modes (by Lanczos) numpy's eigenvalues of the dynamical
# matrix assembled here from SPEC 1, 9 and 10; the csv and table formats carry the same counts;
# bad options exit 2.
# Usage: test_modes_cli.sh PATH/TO/granmod
set -u
granmod=$1
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

"$granmod" pack --n 120 --p0 1e5 --mu-prep 0.3 --seed 2 --out "$work/frictional.json" >/dev/null || fail "pack mu 0.3"
"$granmod" pack --n 120 --p0 1e5 --mu-prep 0 --seed 2 --out "$work/frictionless.json" >/dev/null || fail "pack mu 0"
for name in frictional frictionless; do
  "$granmod" modes "$work/$name.json" --format json --count 12 --solver lanczos --modes-csv "$work/$name.modes_list.csv" \
    >"$work/$name.modes.json" || fail "modes $name"
  "$granmod" modes "$work/$name.json" --format csv >"$work/$name.modes.csv" || fail "modes csv $name"
done
"$granmod" modes "$work/frictional.json" --count 3 --vtk "$work/vtk" >"$work/table.txt" || fail "modes table"
grep -q "rollers" "$work/table.txt" || fail "table names no mechanism classes: $(cat "$work/table.txt")"

/usr/bin/python3 - "$work" <<'PY' || failures=$((failures + 1))
import csv, json, sys
import numpy as np

work = sys.argv[1]

def backbone(n_particles, pairs, need):
    """Particles left after removing those with fewer than `need` contacts, until none."""
    alive = np.ones(n_particles, bool)
    while True:
        count = np.zeros(n_particles, int)
        for i, j in pairs:
            if alive[i] and alive[j]:
                count[i] += 1
                count[j] += 1
        drop = alive & (count < need)
        if not drop.any():
            return alive
        alive &= ~drop


def reference(packing, law, mobilised=1e-6):
    d = json.load(open(packing))
    c = d["contacts"]
    mu = d["contact_parameters"]["friction"]
    n_particles = len(d["particles"]["radius"])
    branch = np.array([c["branch_x"], c["branch_y"], c["branch_z"]]).T
    normal = branch / np.linalg.norm(branch, axis=1)[:, None]
    tangential = np.linalg.norm(np.array([c["tangential_x"], c["tangential_y"], c["tangential_z"]]).T, axis=1)
    force = np.array(c["normal_force"])
    pairs = [(i, j, normal[k], law == "no-slip" and mu > 0 and tangential[k] >= (1 - mobilised) * mu * force[k])
             for k, (i, j) in enumerate(zip(c["first"], c["second"])) if force[k] > 0]
    alive = backbone(n_particles, [(i, j) for i, j, _, _ in pairs], 2 if law == "no-slip" else 4)
    out = {}
    for part, taken in (("whole", np.ones(n_particles, bool)), ("backbone", alive)):
        per = 6 if law == "no-slip" else 3
        index = -np.ones(n_particles, int)
        index[taken] = np.arange(taken.sum())
        rows = []
        for i, j, n, sliding in pairs:
            if not (taken[i] and taken[j]):
                continue
            directions = [n] if per == 3 or sliding else list(np.eye(3))
            for e in directions:
                row = np.zeros(per * taken.sum())
                row[per * index[i]:per * index[i] + 3] -= e
                row[per * index[j]:per * index[j] + 3] += e
                if len(directions) == 3:  # e . (n x rho) = (e x n) . rho, for both spheres
                    row[per * index[i] + 3:per * index[i] + 6] += np.cross(e, n)
                    row[per * index[j] + 3:per * index[j] + 6] += np.cross(e, n)
                rows.append(row)
        dofs = per * taken.sum()
        rank = np.linalg.matrix_rank(np.array(rows)) if rows else 0
        out[part] = {"particles": int(taken.sum()), "degrees_of_freedom": int(dofs), "constraints": len(rows),
                     "rank": int(rank), "mechanisms": int(dofs - rank - 3) if taken.any() else 0,
                     "self_stresses": len(rows) - int(rank)}
    return out

checked = 0
for name in ("frictional", "frictionless"):
    got = json.load(open(f"{work}/{name}.modes.json"))["readings"]
    rows = list(csv.DictReader(open(f"{work}/{name}.modes.csv")))
    assert [r["law"] for r in got] == ["frictionless", "no-slip"], got
    for report in got:
        want = reference(f"{work}/{name}.json", report["law"])
        for part in ("whole", "backbone"):
            for key, value in want[part].items():
                assert report[part][key] == value, (name, report["law"], part, key, report[part][key], value)
                row = next(r for r in rows if r["law"] == report["law"] and r["part"] == part)
                column = {"degrees_of_freedom": "dofs"}.get(key, key)
                assert int(row[column]) == value, (name, part, key, row)
                checked += 1
            classes = report["mechanisms_by_class"]
            assert sum(classes.values()) == report["whole"]["mechanisms"], classes
    mechanisms = got[1]["backbone"]["mechanisms"]
    print(f"{name}: no-slip backbone {got[1]['backbone']['rank']} of {got[1]['backbone']['degrees_of_freedom']}, "
          f"{mechanisms} mechanisms")
print(f"{checked} counts equal numpy's")


def dynamical_spectrum(packing):
    """omega^2 of M^-1/2 (K0 - G) M^-1/2 on the no-slip backbone, the translations lifted away."""
    d = json.load(open(packing))
    mat, c, p = d["material"], d["contacts"], d["particles"]
    mu, nu, rho = mat["shear_modulus"], mat["poisson"], mat["density"]
    radius = np.array(p["radius"])
    n = len(radius)
    pairs = [k for k in range(len(c["first"])) if c["normal_force"][k] > 0]
    alive = backbone(n, [(c["first"][k], c["second"][k]) for k in pairs], 2)
    index = -np.ones(n, int)
    index[alive] = np.arange(alive.sum())
    size = 6 * alive.sum()
    h = np.zeros((size, size))
    for k in pairs:
        i, j = c["first"][k], c["second"][k]
        if not (alive[i] and alive[j]):
            continue
        b = np.array([c["branch_x"][k], c["branch_y"][k], c["branch_z"][k]])
        length, delta = np.linalg.norm(b), c["overlap"][k]
        nrm = b / length
        r_eff = radius[i] * radius[j] / (radius[i] + radius[j])
        a = np.sqrt(r_eff * delta)
        e_star = mu / (1 - nu)
        kn, kt = 2 * e_star * a, 4 * mu * a / (2 - nu)
        force = 4 / 3 * e_star * np.sqrt(r_eff) * delta ** 1.5
        nn = np.outer(nrm, nrm)
        s = kn * nn + kt * (np.eye(3) - nn)
        g = force / length * (np.eye(3) - nn)
        cross = np.array([[0, -nrm[2], nrm[1]], [nrm[2], 0, -nrm[0]], [-nrm[1], nrm[0], 0]])
        # D = -u_i + arm_i n x theta_i + u_j + arm_j n x theta_j; centres: u_j - u_i.
        bd = np.zeros((3, size))
        cd = np.zeros((3, size))
        for sign, q in ((-1, i), (1, j)):
            at = 6 * index[q]
            bd[:, at:at + 3] = sign * np.eye(3)
            bd[:, at + 3:at + 6] = (radius[q] - delta / 2) * cross
            cd[:, at:at + 3] = sign * np.eye(3)
        h += bd.T @ s @ bd - cd.T @ g @ cd
    mass = rho * 4 / 3 * np.pi * radius[alive] ** 3
    m = np.repeat(np.stack([mass, mass, mass, 0.4 * mass * radius[alive] ** 2,
                            0.4 * mass * radius[alive] ** 2, 0.4 * mass * radius[alive] ** 2], 1), 1, 0).ravel()
    dyn = h / np.sqrt(np.outer(m, m))
    t = np.zeros((size, 3))
    for a in range(3):
        t[a::6, a] = np.sqrt(mass)
    t /= np.sqrt(mass.sum())
    values = np.linalg.eigvalsh(dyn + 10 * np.abs(dyn).sum(1).max() * t @ t.T)
    return values, np.mean(np.diag(dyn))


for name in ("frictional", "frictionless"):
    got = json.load(open(f"{work}/{name}.modes.json"))["readings"][1]["modes"]
    listed = [r for r in csv.DictReader(open(f"{work}/{name}.modes_list.csv")) if r["law"] == "no-slip"]
    values, mean = dynamical_spectrum(f"{work}/{name}.json")
    assert abs(got["mean_diagonal_rad2_per_s2"] - mean) < 1e-9 * mean, (got["mean_diagonal_rad2_per_s2"], mean)
    assert got["negative"] == int((values[:12] < -1e-9 * mean).sum()), (name, got["negative"], values[:12])
    for k, mode in enumerate(got["modes"]):
        assert abs(mode["omega2_rad2_per_s2"] - values[k]) < 1e-8 * mean, (name, k, mode, values[k])
        assert float(listed[k]["omega2_rad2_per_s2"]) == mode["omega2_rad2_per_s2"], (listed[k], mode)
    print(f"{name}: the 12 lowest omega^2 equal numpy's ({got['negative']} negative)")
PY

# The VTK file: each mode's shape as point vectors, the largest translation 1 m on the particle
# the table names, the ids in the file's own order.
/usr/bin/python3 - "$work" <<'PY' || failures=$((failures + 1))
import json, subprocess, sys
import xml.etree.ElementTree as ET
import numpy as np
work = sys.argv[1]
root = ET.parse(f"{work}/vtk/frictional_modes_particles.vtp").getroot()
arrays = {a.get("Name"): np.array(a.text.split(), float) for a in root.iter("DataArray")}
assert "no_slip_mode_03_theta" in arrays and "frictionless_mode_01_u" not in arrays, sorted(arrays)
modes = json.load(open(f"{work}/frictional.modes.json"))["readings"][1]["modes"]["modes"]
ids = arrays["id"].astype(int)
for k in range(3):
    u = arrays[f"no_slip_mode_{k + 1:02d}_u"].reshape(-1, 3)
    size = np.linalg.norm(u, axis=1)
    assert abs(size.max() - 1) < 1e-12, size.max()
    # The largest translation sits where the largest share of the mass-weighted mode does for
    # a mode on one sphere.
    if modes[k]["largest_share"] > 0.9:
        assert ids[size.argmax()] == modes[k]["largest_particle_id"], (k, ids[size.argmax()], modes[k])
print("vtk: 3 modes' shapes, largest where the table says")
PY

# D(omega): dense on these small packings; its bins sum to the non-negative modes' fraction.
"$granmod" modes "$work/frictionless.json" --law no-slip --count 0 --dos-csv "$work/dos.csv" --dos-bins 50 \
  --format json >"$work/dos.json" || fail "modes --dos-csv"
/usr/bin/python3 - "$work" <<'PY' || failures=$((failures + 1))
import json, sys
import pandas as pd
work = sys.argv[1]
d = pd.read_csv(f"{work}/dos.csv")
assert list(d.columns) == ["law", "omega_rad_per_s", "density_s_per_rad", "density_over_omega2_s3_per_rad3"], d.columns
dos = json.load(open(f"{work}/dos.json"))["readings"][0]["density_of_states"]
width = dos["omega_max_rad_per_s"] / 50
assert len(d) == 50 and abs(d["omega_rad_per_s"][0] - width / 2) < 1e-9 * width
total = d["density_s_per_rad"].sum() * width + dos["negative_fraction"]
assert abs(total - 1) < 1e-12, total
print(f"D(omega): 50 bins, negative fraction {dos['negative_fraction']:.3g}, the rest in the bins")
PY

# --no-rank: the same modes and O(N) counts, the rank's own counts null (the reference above holds
# those; here the two runs must agree where both answer and the skipped ones must say so).
"$granmod" modes "$work/frictional.json" --format json --count 12 --solver lanczos --no-rank \
  >"$work/no_rank.json" || fail "modes --no-rank"
/usr/bin/python3 - "$work" <<'PY' || failures=$((failures + 1))
import json, sys
work = sys.argv[1]
ranked = json.load(open(f"{work}/frictional.modes.json"))["readings"]
skipped = json.load(open(f"{work}/no_rank.json"))["readings"]
for a, b in zip(ranked, skipped):
    for part in ("whole", "backbone"):
        for key in ("particles", "contacts", "sliding_contacts", "z", "degrees_of_freedom", "constraints",
                    "maxwell_count"):
            assert a[part][key] == b[part][key], (a["law"], part, key)
        for key in ("rank", "mechanisms", "self_stresses", "rank_tolerance", "smallest_pivot"):
            assert b[part][key] is None, (a["law"], part, key, b[part][key])
    assert b["mechanisms_by_class"]["rollers"] == a["mechanisms_by_class"]["rollers"]
    assert b["mechanisms_by_class"]["extended"] is None and b["isostatic_z"] == a["isostatic_z"]
    if a["modes"]:
        assert [m["omega2_rad2_per_s2"] for m in a["modes"]["modes"]] == \
               [m["omega2_rad2_per_s2"] for m in b["modes"]["modes"]], a["law"]
print("--no-rank: the same modes and counts, the rank's null")
PY

expect_usage_error "--law" modes "$work/frictional.json" --law sliding
expect_usage_error "--rank-tolerance" modes "$work/frictional.json" --rank-tolerance 2
expect_usage_error "--mobilised-tolerance" modes "$work/frictional.json" --mobilised-tolerance 0
expect_usage_error "missing.json" modes "$work/missing.json"
expect_usage_error "--solver" modes "$work/frictional.json" --solver arpack
# The turning is a term of the linear response, which only the MINRES path (GMRES there) solves.
expect_usage_error "--tangential-turning" probe "$work/frictional.json" --tangential-turning
expect_usage_error "--tangential-turning" probe "$work/frictional.json" --linear --tangential-turning --solver ldlt
expect_usage_error "--dos-bins" modes "$work/frictional.json" --density-of-states --dos-bins 1
expect_usage_error "--dos-method" modes "$work/frictional.json" --density-of-states --dos-method slq
expect_usage_error "--modes-csv" modes "$work/frictional.json" --modes-csv "$work/no/such/folder/m.csv"
finish modes
