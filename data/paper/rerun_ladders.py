"""The ladders of some of data/paper's points run again on their own packings (issue 43: the
exact rung's solver changed, and with it its cost), the rest of each point left as it was.

    /usr/bin/python3 data/paper/rerun_ladders.py GRANMOD SWEEP_DIR PACKING_DIR [MU_PREP]

PACKING_DIR holds packings named as the points (mu_0_p0_50000_seed_1.json, ...): a sweep's
--keep-packings folder, or remade one by one, bit for bit, with the preparation the point's
`protocol` names (gas: `granmod pack --n 10000 --p0 5e4 --mu-prep M --seed S`; load: `granmod
pack --from` the previous pressure's packing at the next p0). Every point of that mu_prep
(default 0) with a packing there gets the ladder of `granmod probe PACKING --ladder --tolerance
T --threads 1` (T the sweep's probe tolerance, one thread as the sweep ran its points), and its
ladder_seconds and point_seconds follow; the nonlinear rung must come out as the point's (the
same packing, the same probes) to 1e-9, else the packing is not the point's and nothing is
written. Then `granmod sweep --merge SWEEP_DIR` rebuilds the tables.
"""
import json
import os
import subprocess
import sys

granmod, sweep, packings = sys.argv[1:4]
mu_prep = float(sys.argv[4]) if len(sys.argv) > 4 else 0.0
updated = []
for name in sorted(os.listdir(f"{sweep}/points")):
    point_path, packing = f"{sweep}/points/{name}", f"{packings}/{name}"
    point = json.load(open(point_path))
    row = point["row"]
    if row["mu_prep"] != mu_prep or not os.path.exists(packing):
        continue
    tolerance = point["settings"]["probe_tolerance"]
    document = json.loads(subprocess.run(
        [granmod, "probe", packing, "--ladder", "--tolerance", repr(tolerance), "--threads", "1", "--format", "json"],
        check=True, capture_output=True, text=True).stdout)
    ladder = [{"model": r["model"], "bulk": r["bulk"], "shear_iso": r["shear_iso"], "seconds": r["seconds"],
               "bulk_error": r["relative_error"]["bulk"], "shear_iso_error": r["relative_error"]["shear_iso"]}
              for r in document["ladder"]]
    old = {r["model"]: r for r in point["ladder"]}
    new = {r["model"]: r for r in ladder}
    for modulus in ("bulk", "shear_iso"):
        change = new["nonlinear"][modulus] / old["nonlinear"][modulus] - 1
        if abs(change) > 1e-9:
            sys.exit(f"{packing}: the nonlinear rung's {modulus} is {change:.3g} off the point's: not its packing")
    seconds = sum(r["seconds"] for r in ladder)
    row["point_seconds"] += seconds - row["ladder_seconds"]
    row["ladder_seconds"] = seconds
    point["ladder"] = ladder
    with open(point_path, "w") as out:
        json.dump(point, out, indent=1)  # the sweep's own layout
        out.write("\n")
    linear = new["linear_response"]
    updated.append(name)
    print(f"{name}: linear_response {old['linear_response']['seconds']:.2f} s -> {linear['seconds']:.2f} s "
          f"({document['linear_response']['solver'].split(',')[0]}), bulk {linear['bulk'] / old['linear_response']['bulk'] - 1:+.2g}, "
          f"shear_iso {linear['shear_iso'] / old['linear_response']['shear_iso'] - 1:+.2g}; "
          f"nonlinear {new['nonlinear']['seconds']:.2f} s")
print(f"{len(updated)} points rewritten; now: {granmod} sweep --merge {sweep}")
