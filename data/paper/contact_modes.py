#!/usr/bin/python3
"""The paper's hypothesis at the contacts (issue 42): is a contact's shear irreversibility
(zeta_c = |u_c(B) - u_c(R)| / |u_c(F) - u_c(R)|, the shear probe's, granmod probe
--contact-ratios) large where the soft modes move it? For each packing: the lowest COUNT no-slip
modes with the tangential forces' turning (granmod.modes, docs/modes.md), mass-normalised (m
for translations, (2/5) m R^2 for rotations), and each contact's soft-mode amplitude
A_c = sum_k |Delta_k(c)|^2, Delta_k(c) the mode's relative displacement of the two contact
points (centres and rotations at the arms R - delta/2, as the probe measures u_c); then the
Spearman rank correlation of zeta_c and A_c over the backbone's contacts, and zeta's mean over
the tenth of the contacts the modes move most against the rest.

    PYTHONPATH=build/release/python /usr/bin/python3 data/paper/contact_modes.py OUT_CSV PACKING...
                                                     [--count 200] [--threads 2]

One row per packing: packing, mu_prep, p0_Pa, n, Z_star, modes, contacts, spearman_rho, zeta_top_tenth,
zeta_rest, top_over_rest, negative_modes (with the turning).
"""
import argparse
import csv
import sys

import numpy as np
import pandas as pd

import granmod


def contact_amplitudes(packing, reading):
    """A_c for each contact of the packing whose two particles carry the modes, by id pair."""
    modes = reading["modes"]
    ids = np.asarray(modes["particle_id"])
    u, theta = np.asarray(modes["shapes_u"]), np.asarray(modes["shapes_theta"])
    place = {int(i): k for k, i in enumerate(ids)}
    radius_of_id = dict(zip(np.asarray(packing.id).tolist(), np.asarray(packing.radius)))
    radius = np.array([radius_of_id[int(i)] for i in ids])
    mass = (4 / 3) * np.pi * radius ** 3  # the density cancels in the ranks
    inertia = 0.4 * mass * radius ** 2
    norms = np.sqrt((mass[None, :, None] * u ** 2).sum(axis=(1, 2)) + (inertia[None, :, None] * theta ** 2).sum(axis=(1, 2)))
    u, theta = u / norms[:, None, None], theta / norms[:, None, None]
    c = packing.contacts()
    first, second = np.asarray(c["first"]), np.asarray(c["second"])
    pid = np.asarray(packing.id)
    branch, overlap = np.asarray(c["branch"]), np.asarray(c["overlap"])
    amplitudes = {}
    for k in range(len(first)):
        a, b = int(pid[first[k]]), int(pid[second[k]])
        if a not in place or b not in place:
            continue  # a rattler's contact
        n = branch[k] / np.linalg.norm(branch[k])
        arm_a = radius_of_id[a] - overlap[k] / 2
        arm_b = radius_of_id[b] - overlap[k] / 2
        i, j = place[a], place[b]
        delta = u[:, j] - u[:, i] - np.cross(arm_a * theta[:, i] + arm_b * theta[:, j], n)
        amplitudes[(min(a, b), max(a, b))] = float((delta ** 2).sum())
    return amplitudes


def analyse(path, count, threads):
    packing = granmod.read_packing(path)
    shear = granmod.probe(packing, mode="shear", per_contact=True, threads=threads)
    reading = granmod.modes(packing, law="no-slip", count=count, threads=threads,
                            tangential_turning=True)["readings"][0]
    amplitudes = contact_amplitudes(packing, reading)
    ratios = shear["per_contact"]
    rows = [(amplitudes[(min(a, b), max(a, b))], z) for a, b, z in
            zip(ratios["first_id"].tolist(), ratios["second_id"].tolist(), ratios["zeta"].tolist())
            if (min(a, b), max(a, b)) in amplitudes and z == z]
    table = pd.DataFrame(rows, columns=["amplitude", "zeta"])
    top = table["amplitude"] >= table["amplitude"].quantile(0.9)
    parameters = packing.provenance.get("result", {}).get("parameters", packing.provenance.get("parameters", {}))
    return {"packing": path, "mu_prep": parameters.get("mu_prep", ""), "p0_Pa": parameters.get("p0", ""),
            "n": len(packing.radius), "Z_star": shear["reference"]["Z_star"], "modes": count, "contacts": len(table),
            "spearman_rho": table["zeta"].corr(table["amplitude"], method="spearman"),
            "zeta_top_tenth": table["zeta"][top].mean(), "zeta_rest": table["zeta"][~top].mean(),
            "top_over_rest": table["zeta"][top].mean() / table["zeta"][~top].mean(),
            "negative_modes": reading["modes"]["negative"]}


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("out")
    parser.add_argument("packings", nargs="+")
    parser.add_argument("--count", type=int, default=200)
    parser.add_argument("--threads", type=int, default=1)
    a = parser.parse_args(argv[1:])
    rows = []
    for path in a.packings:
        rows.append(analyse(path, a.count, a.threads))
        print(", ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in rows[-1].items()),
              file=sys.stderr)
    with open(a.out, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)


if __name__ == "__main__":
    main(sys.argv)
