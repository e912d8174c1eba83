"""What the tangential forces' turning changes in data/paper's moduli (issue 42): the exact
linear response of each of the sweep's kept packings without the turning and with it (`granmod
probe PACKING --linear --solver cholmod-minres`, then with `--tangential-turning`: GMRES
preconditioned by the LU of the non-symmetric K, docs/probe.md), one row per packing beside the
nonlinear probe's moduli of ladder.csv, and both readings' error against those.

    /usr/bin/python3 data/paper/turning_columns.py GRANMOD SWEEP_DIR [OUT_CSV]

SWEEP_DIR is a sweep run with --keep-packings (for data/paper, `granmod sweep --scale paper
--keep-packings --out SWEEP_DIR`: its packings are data/paper's, bit for bit, the sweep being
seeded); OUT_CSV defaults to SWEEP_DIR/turning.csv. Prints the changes' range per mu_prep.
"""
import csv
import json
import os
import subprocess
import sys


def linear(packing, *extra):
    run = subprocess.run([granmod, "probe", packing, "--linear", "--solver", "cholmod-minres", "--threads", "2",
                          "--format", "json", *extra], check=True, capture_output=True, text=True)
    return json.loads(run.stdout)


granmod, sweep = sys.argv[1:3]
out = sys.argv[3] if len(sys.argv) > 3 else os.path.join(sweep, "turning.csv")
rows = []
for name in sorted(os.listdir(f"{sweep}/points")):
    point = json.load(open(f"{sweep}/points/{name}"))
    row = point["row"]
    nonlinear = {r["model"]: r for r in point["ladder"]}["nonlinear"]
    packing = f"{sweep}/packings/{name}"
    plain, turned = linear(packing), linear(packing, "--tangential-turning")
    record = {"mu_prep": row["mu_prep"], "p0_Pa": row["p0_Pa"], "seed": row["seed"], "Z_star": row["Z_star"]}
    for modulus in ("bulk", "shear_iso"):
        record[f"{modulus}_Pa"] = plain[modulus]
        record[f"{modulus}_turned_Pa"] = turned[modulus]
        record[f"{modulus}_change"] = turned[modulus] / plain[modulus] - 1
        record[f"{modulus}_nonlinear_Pa"] = nonlinear[modulus]
        record[f"{modulus}_error"] = plain[modulus] / nonlinear[modulus] - 1
        record[f"{modulus}_turned_error"] = turned[modulus] / nonlinear[modulus] - 1
    record.update({"iterations": plain["iterations"], "iterations_turned": turned["iterations"],
                   "factor_nonzeros": plain["factor_nonzeros"], "lu_nonzeros": turned["lu_nonzeros"],
                   "seconds": plain["seconds"], "seconds_turned": turned["seconds"]})
    rows.append(record)
    print(f"{name}: shear {record['shear_iso_change']:+.2e}, bulk {record['bulk_change']:+.2e}, "
          f"{turned['iterations']} iterations, {turned['seconds']:.1f} s", flush=True)
with open(out, "w", newline="") as f:
    writer = csv.DictWriter(f, fieldnames=list(rows[0]))
    writer.writeheader()
    writer.writerows(rows)

for mu in sorted({r["mu_prep"] for r in rows}):
    kept = [r for r in rows if r["mu_prep"] == mu]
    for modulus in ("bulk", "shear_iso"):
        change = [r[f"{modulus}_change"] for r in kept]
        plain = [abs(r[f"{modulus}_error"]) for r in kept]
        turned = [abs(r[f"{modulus}_turned_error"]) for r in kept]
        closer = sum(t < p for t, p in zip(turned, plain))
        print(f"mu_prep {mu:g} {modulus}: change {min(change):+.2e} .. {max(change):+.2e}; |error| against the "
              f"nonlinear probe plain {min(plain):.2e} .. {max(plain):.2e}, turned {min(turned):.2e} .. "
              f"{max(turned):.2e}; turned closer on {closer} of {len(kept)}")
