"""The kinematic columns of data/paper (issue 42): `granmod modes` on each of the sweep's kept
packings, one row per packing beside its irreversibility, and the rank correlations that test
the paper's hypothesis (claim (e): irreversibility comes with mechanisms and soft modes). omega*
is the boson peak of the no-slip reading's density of states with the tangential forces'
turning (docs/modes.md), reduced by the typical frequency, the square root of the dynamical
matrix's mean diagonal, so that packings at different pressures compare.

    /usr/bin/python3 data/paper/modes_columns.py GRANMOD SWEEP_DIR [OUT_CSV]

SWEEP_DIR is a sweep run with --keep-packings (for data/paper, `granmod sweep --scale paper
--keep-packings --out SWEEP_DIR`: its packings are data/paper's, bit for bit, the sweep being
seeded); OUT_CSV defaults to SWEEP_DIR/modes.csv, where notebooks/figures.ipynb looks for it
(claim (e) and its figure). Prints the correlations.
"""
import csv
import json
import os
import subprocess
import sys

from scipy.stats import spearmanr


def boson_peak(packing):
    """omega* of the no-slip reading with the tangential turning (its rollers neutral: without
    it their negative modes blur the density's low end at mu_prep 1), rad/s."""
    run = subprocess.run([granmod, "modes", packing, "--law", "no-slip", "--count", "0", "--no-rank",
                          "--tangential-turning", "--density-of-states", "--format", "json"],
                         check=True, capture_output=True, text=True)
    return json.loads(run.stdout)["readings"][0]["density_of_states"]["omega_star_rad_per_s"]


granmod, sweep = sys.argv[1:3]
out = sys.argv[3] if len(sys.argv) > 3 else os.path.join(sweep, "modes.csv")
rows = []
for name in sorted(os.listdir(f"{sweep}/points")):
    point = json.load(open(f"{sweep}/points/{name}"))["row"]
    packing = f"{sweep}/packings/{name}"
    document = json.loads(subprocess.run([granmod, "modes", packing, "--count", "20", "--format", "json"],
                                         check=True, capture_output=True, text=True).stdout)
    readings = {r["law"]: r for r in document["readings"]}
    no_slip, frictionless = readings["no-slip"], readings["frictionless"]
    b, modes = no_slip["backbone"], no_slip["modes"]
    lowest = modes["modes"][0]["omega2_rad2_per_s2"] / modes["mean_diagonal_rad2_per_s2"]
    omega_star = boson_peak(packing)  # None where unresolved
    rows.append({
        "mu_prep": point["mu_prep"], "p0_Pa": point["p0_Pa"], "seed": point["seed"], "Z_star": point["Z_star"],
        "zeta_shear": point["zeta_shear"], "zeta_volume": point["zeta_volume"],
        "backbone_particles": b["particles"], "mechanisms": b["mechanisms"],
        "mechanisms_per_particle": b["mechanisms"] / b["particles"],
        "rollers": no_slip["mechanisms_by_class"]["rollers"], "extended": no_slip["mechanisms_by_class"]["extended"],
        "self_stresses_per_particle": b["self_stresses"] / b["particles"],
        "sliding_contacts": b["sliding_contacts"], "isostatic_z": no_slip["isostatic_z"],
        "z_above_isostatic": b["z"] - no_slip["isostatic_z"],
        "negative_modes_of_20": modes["negative"], "lowest_omega2_over_mean_diagonal": lowest,
        "omega_star_rad_per_s": omega_star if omega_star is not None else "",
        "omega_star_reduced": omega_star / modes["mean_diagonal_rad2_per_s2"] ** 0.5 if omega_star is not None else "",
        "frictionless_backbone_mechanisms": (frictionless["backbone"]["mechanisms"]
                                             if frictionless["backbone"]["particles"] else ""),
    })
with open(out, "w", newline="") as f:
    writer = csv.DictWriter(f, fieldnames=list(rows[0]))
    writer.writeheader()
    writer.writerows(rows)

for key, words in (("mechanisms_per_particle", "no-slip mechanisms per backbone sphere"),
                   ("z_above_isostatic", "Z* above the generalised isostatic Z"),
                   ("negative_modes_of_20", "negative modes among the 20 lowest"),
                   ("self_stresses_per_particle", "states of self-stress per sphere"),
                   ("omega_star_reduced", "omega* / sqrt(mean diagonal), where resolved")):
    kept = [r for r in rows if r[key] != ""]
    if len(kept) < 3:
        print(f"zeta_shear against {words}: {len(kept)} packings, no correlation")
        continue
    values = [r[key] for r in kept]
    rho, p = spearmanr([r["zeta_shear"] for r in kept], values)
    print(f"zeta_shear against {words} ({min(values):.3g}-{max(values):.3g}): Spearman rho {rho:.2f} (p {p:.1e})")
