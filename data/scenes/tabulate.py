"""data/scenes (issue 43): the four sweeps of make.sh as one table and one figure.

    /usr/bin/python3 data/scenes/tabulate.py SWEEPS_FOLDER OUT_FOLDER

scenes.csv: one row per packing (size ratio, mu_prep, seed) with its state, its probes and its
ladder's moduli (the six-component nonlinear probe's isotropic bulk and shear, the linear
response's, the theory rungs' with the packing's Z*, phi and p and the number-mean diameter),
and the measured over theory ratios; units in the column names. ladder.csv: every rung.
measured_over_theory.png: those ratios against the size ratio.
"""
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

RATIOS = ["1", "1.4", "2", "3"]


def read(sweeps: Path):
    rows, rungs = [], []
    for ratio in RATIOS:
        folder = sweeps / f"ratio_{ratio}"
        sweep = pd.read_csv(folder / "sweep.csv")
        ladder = pd.read_csv(folder / "ladder.csv")
        sweep.insert(0, "size_ratio", float(ratio))
        ladder.insert(0, "size_ratio", float(ratio))
        rows.append(sweep)
        rungs.append(ladder)
    return pd.concat(rows, ignore_index=True), pd.concat(rungs, ignore_index=True)


def table(sweep: pd.DataFrame, ladder: pd.DataFrame) -> pd.DataFrame:
    keys = ["size_ratio", "mu_prep", "seed"]
    out = sweep[keys].copy()
    out["converged"] = sweep["converged"]
    out["phi"] = sweep["phi"]
    out["Z_star"] = sweep["Z_star"]
    out["rattler_fraction"] = sweep["rattler_fraction"]
    out["rattler_volume_fraction"] = sweep["rattler_volume_fraction"]
    out["pressure_Pa"] = sweep["pressure_Pa"]
    out["preparation_steps"] = sweep["preparation_steps"]
    out["bulk_probe_Pa"] = sweep["bulk_Pa"]         # volume probe, (dsigma_kk/3)/de
    out["shear_12_probe_Pa"] = sweep["shear_12_Pa"]        # shear probe, dsigma_12/dgamma_12 (C66)
    wide = ladder.pivot_table(index=keys, columns="model", values=["bulk_Pa", "shear_iso_Pa"])
    for model in ["nonlinear", "linear_response", "theory_exponential", "theory_fitted", "affine"]:
        for quantity, name in [("bulk_Pa", "bulk"), ("shear_iso_Pa", "shear_iso")]:
            out[f"{name}_{model}_Pa"] = wide[(quantity, model)].reindex(pd.MultiIndex.from_frame(out[keys])).values
    for quantity in ["bulk", "shear_iso"]:
        measured = out[f"{quantity}_nonlinear_Pa"]
        out[f"{quantity}_over_theory_exponential"] = measured / out[f"{quantity}_theory_exponential_Pa"]
        out[f"{quantity}_over_theory_fitted"] = measured / out[f"{quantity}_theory_fitted_Pa"]
        out[f"{quantity}_over_affine"] = measured / out[f"{quantity}_affine_Pa"]
    return out


def figure(scenes: pd.DataFrame, path: Path) -> None:
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6), sharey=True)
    for ax, quantity, title in [(axes[0], "bulk", "bulk modulus"), (axes[1], "shear_iso", "shear modulus (isotropic)")]:
        for mu, marker in [(0.0, "o"), (0.3, "s")]:
            part = scenes[scenes["mu_prep"] == mu].groupby("size_ratio")
            for column, style, label in [(f"{quantity}_over_theory_exponential", "-", "theory (exponential forces)"),
                                         (f"{quantity}_over_affine", ":", "affine network")]:
                mean, spread = part[column].mean(), part[column].std()
                ax.errorbar(mean.index, mean.values, yerr=spread.values, marker=marker, linestyle=style,
                            capsize=3, label=f"mu_prep {mu:g}, / {label}")
        ax.axhline(1.0, color="grey", linewidth=0.8)
        ax.set_xlabel("size ratio d_large / d_small (50:50 by number)")
        ax.set_title(title)
    axes[0].set_ylabel("nonlinear probe / model")
    axes[1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main() -> None:
    sweeps, out = Path(sys.argv[1]), Path(sys.argv[2])
    sweep, ladder = read(sweeps)
    scenes = table(sweep, ladder)
    scenes.to_csv(out / "scenes.csv", index=False)
    ladder.to_csv(out / "ladder.csv", index=False)
    figure(scenes, out / "measured_over_theory.png")
    summary = scenes.groupby(["mu_prep", "size_ratio"])[
        ["phi", "Z_star", "rattler_fraction", "rattler_volume_fraction", "preparation_steps", "bulk_over_theory_exponential",
         "shear_iso_over_theory_exponential", "bulk_over_affine", "shear_iso_over_affine"]].mean()
    print(summary.to_string(float_format=lambda v: f"{v:.4g}"))


if __name__ == "__main__":
    main()
