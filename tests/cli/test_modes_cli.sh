#!/usr/bin/env bash
# granmod modes from the outside: on small made packings (frictional and frictionless) its
# counts equal an independent dense reference written here from SPEC 10 (numpy's SVD rank of
# the rigidity matrix read from the packing file, the backbone by iterative removal, sliding at
# the Coulomb limit); the csv and table formats carry the same counts; bad options exit 2.
# Usage: test_modes_cli.sh PATH/TO/granmod
set -u
granmod=$1
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

"$granmod" pack --n 120 --p0 1e5 --mu-prep 0.3 --seed 2 --out "$work/frictional.json" >/dev/null || fail "pack mu 0.3"
"$granmod" pack --n 120 --p0 1e5 --mu-prep 0 --seed 2 --out "$work/frictionless.json" >/dev/null || fail "pack mu 0"
for name in frictional frictionless; do
  "$granmod" modes "$work/$name.json" --format json >"$work/$name.modes.json" || fail "modes $name"
  "$granmod" modes "$work/$name.json" --format csv >"$work/$name.modes.csv" || fail "modes csv $name"
done
"$granmod" modes "$work/frictional.json" >"$work/table.txt" || fail "modes table"
grep -q "rollers" "$work/table.txt" || fail "table names no mechanism classes: $(cat "$work/table.txt")"

/usr/bin/python3 - "$work" <<'PY' || failures=$((failures + 1))
import csv, json, sys
import numpy as np

work = sys.argv[1]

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
    need = 2 if law == "no-slip" else 4
    alive = np.ones(n_particles, bool)
    while True:  # the backbone: remove particles with fewer than `need` contacts, until none
        count = np.zeros(n_particles, int)
        for i, j, _, _ in pairs:
            if alive[i] and alive[j]:
                count[i] += 1
                count[j] += 1
        drop = alive & (count < need)
        if not drop.any():
            break
        alive &= ~drop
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
    got = json.load(open(f"{work}/{name}.modes.json"))["rigidity"]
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
PY

expect_usage_error "--law" modes "$work/frictional.json" --law sliding
expect_usage_error "--rank-tolerance" modes "$work/frictional.json" --rank-tolerance 2
expect_usage_error "--mobilised-tolerance" modes "$work/frictional.json" --mobilised-tolerance 0
expect_usage_error "missing.json" modes "$work/missing.json"
finish modes
