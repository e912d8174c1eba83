#!/usr/bin/python3
"""The refit figure (issue 25): a sweep's measured moduli, over phi (1 - x0) <K_N> / (pi d),
against Z*, with the paper's published pair-fluctuation curve, the average-strain line, and each
refit (granmod fit-theory --out) with its 95 % bootstrap band.

    /usr/bin/python3 scripts/plot_refit.py SWEEP_DIR OUT.png REFIT.json [REFIT.json ...]

Needs python3-matplotlib (Debian). Reads SWEEP_DIR/sweep.csv and SWEEP_DIR/theory_curve.csv.
"""
import csv
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def main(argv):
    if len(argv) < 4:
        sys.exit(__doc__)
    folder, out, refits = argv[1], argv[2], argv[3:]
    rows = [r for r in read_csv(f"{folder}/sweep.csv") if r["converged"] == "true"]
    curve = read_csv(f"{folder}/theory_curve.csv")
    figure, axes = plt.subplots(1, 2, figsize=(10, 4.2))
    colours = ["tab:red", "tab:green", "tab:purple"]
    for axis, (modulus, measured, theory_as, theory_fl) in zip(
        axes, [("bulk", "bulk_Pa", "bulk_as", "bulk_fl"), ("shear", "shear_12_Pa", "shear_iso_as", "shear_iso_fl")]
    ):
        z_curve = [float(c["Z"]) for c in curve]
        axis.plot(z_curve, [float(c[theory_as]) for c in curve], "k:", label="average strain")
        axis.plot(z_curve, [float(c[theory_fl]) for c in curve], "k--", label="pair fluctuation (paper)")
        for k, path in enumerate(refits):
            refit = json.load(open(path))
            band = refit["band"]
            z = [b["Z_star"] for b in band]
            colour = colours[k % len(colours)]
            name = f"refit, {refit['form']} form" + (" (constrained)" if refit.get("constrained") else "")
            axis.plot(z, [b[f"{modulus}_fit"] for b in band], color=colour, label=name)
            axis.fill_between(
                z, [b[f"{modulus}_low"] for b in band], [b[f"{modulus}_high"] for b in band], color=colour, alpha=0.2
            )
        for mu, marker in zip(sorted({r["mu_prep"] for r in rows}, key=float), "osD^v"):
            points = [r for r in rows if r["mu_prep"] == mu]
            axis.plot(
                [float(r["Z_star"]) for r in points],
                [float(r[measured]) / float(r["modulus_scale_Pa"]) for r in points],
                marker,
                color="tab:blue",
                markerfacecolor="none",
                label=f"DEM, mu_prep {mu}",
            )
        axis.set_xlabel("Z*")
        axis.set_ylabel(("Theta" if modulus == "bulk" else "G") + " / (phi (1 - x0) <K_N> / (pi d))")
        axis.set_xlim(4, 22 / 3)
    axes[0].legend(fontsize=7)
    figure.suptitle("Refitted closed form against the DEM (bands: 95 % bootstrap over packings)", fontsize=10)
    figure.tight_layout()
    figure.savefig(out, dpi=120)


if __name__ == "__main__":
    main(sys.argv)
