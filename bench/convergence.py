#!/usr/bin/python3
"""The simulation's own speed-accuracy trade (issue 26): how the probe's moduli, zeta, chi and
Z* depend on the probe strain, the relaxation tolerance and the number of spheres, each with its
cost. Runs granmod (pack, probe, probe --linear) and writes one CSV per scan into OUT:

    /usr/bin/python3 bench/convergence.py strain    GRANMOD OUT [--n 1000] [--mu 0,0.3] [--seed 1]
    /usr/bin/python3 bench/convergence.py tolerance GRANMOD OUT [--n 1000] [--mu 0,0.3] [--seed 1]
    /usr/bin/python3 bench/convergence.py size      GRANMOD OUT [--sizes 500,1000,2000,5000] [--mu 0,0.3]
                                                    [--seeds 1,2,3,4,5] [--threads 1] [--probe-tolerance 1e-5]
    /usr/bin/python3 bench/convergence.py plot      OUT          (figures from the CSVs there)

All packings at p0 = 100 kPa (the paper's glass, d = 0.2 mm). A scan's rows are appended as they
finish, and a row already in its CSV is not run again, so a scan can be stopped and resumed; a
stopped preparation resumes from the checkpoint `granmod pack` writes every 300 s.
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys
import time

P0 = "1e5"


def run(cmd):
    start = time.time()
    done = subprocess.run(cmd, capture_output=True, text=True)
    return done.returncode, done.stdout, done.stderr.strip().splitlines()[-1:] or [""], time.time() - start


def pack(granmod, out, n, mu, seed, tolerance="1e-4", threads="1"):
    path = f"{out}/packings/n{n}_mu{mu}_seed{seed}_tol{tolerance}.json"
    summary = path + ".summary.json"
    if not os.path.exists(summary):
        os.makedirs(f"{out}/packings", exist_ok=True)
        status, stdout, err, _ = run([granmod, "pack", "--n", str(n), "--p0", P0, "--mu-prep", str(mu), "--seed",
                                      str(seed), "--unbalanced-tolerance", tolerance, "--threads", threads,
                                      "--out", path, "--format", "json", "--quiet", "--resume"])
        if status != 0:
            sys.exit(f"pack n {n} mu {mu} seed {seed} tolerance {tolerance}: status {status}: {err[0]}")
        open(summary, "w").write(stdout)
    return path, json.load(open(summary))


def probe(granmod, path, *options):
    status, stdout, err, seconds = run([granmod, "probe", path, "--format", "json", "--quiet", *options])
    return status, (json.loads(stdout) if status == 0 else None), err[0], seconds


# Columns of the previous release (no units; "shear" was the shear probe's C66), renamed when a
# CSV that has them is read, its values unchanged.
RENAMED = {"modulus": "modulus_Pa", "central_modulus": "central_modulus_Pa", "linear_modulus": "linear_modulus_Pa",
           "bulk": "bulk_Pa", "shear": "shear_12_Pa", "bulk_linear": "bulk_linear_Pa",
           "shear_linear": "shear_12_linear_Pa"}


def read_rows(path):
    """The rows of one scan's CSV, its header brought to this release's names (rewritten in place)."""
    with open(path, newline="") as f:
        table = list(csv.reader(f))
    if table and any(c in RENAMED for c in table[0]):
        table[0] = [RENAMED.get(c, c) for c in table[0]]
        with open(path + ".tmp", "w", newline="") as f:
            csv.writer(f).writerows(table)
        os.replace(path + ".tmp", path)
    return [dict(zip(table[0], row)) for row in table[1:]]


class Rows:
    """A CSV that grows row by row; `done(key)` says whether a row with these key columns is in."""

    def __init__(self, path, columns, key):
        self.path, self.columns, self.key = path, columns, key
        self.seen = set()
        if os.path.exists(path):
            for row in read_rows(path):
                self.seen.add(tuple(row[k] for k in key))
        else:
            with open(path, "w", newline="") as f:
                csv.writer(f).writerow(columns)

    def done(self, **key):
        return tuple(str(key[k]) for k in self.key) in self.seen

    def add(self, row):
        with open(self.path, "a", newline="") as f:
            csv.writer(f).writerow([row.get(c, "") for c in self.columns])
        self.seen.add(tuple(str(row[k]) for k in self.key))
        print(", ".join(f"{c}={row.get(c, '')}" for c in self.columns[:8]), file=sys.stderr)


def strain_scan(a):
    rows = Rows(f"{a.out}/strain.csv",
                ["n", "mu_prep", "seed", "mode", "strain", "status", "modulus_Pa", "central_modulus_Pa", "linear_modulus_Pa",
                 "steps", "seconds", "message"], ["n", "mu_prep", "seed", "mode", "strain"])
    strains = [10 ** (e / 2) for e in range(-16, -3)]  # 1e-8 to 1e-2, half decades
    for mu in a.mu.split(","):
        path, _ = pack(a.granmod, a.out, a.n, mu, a.seed)
        _, linear, _, _ = probe(a.granmod, path, "--linear")
        for mode in ("volume", "shear"):
            reference = linear["bulk"] if mode == "volume" else linear["shear_12"]
            for strain in strains:
                if rows.done(n=a.n, mu_prep=mu, seed=a.seed, mode=mode, strain=f"{strain:.3g}"):
                    continue
                status, result, message, seconds = probe(a.granmod, path, "--mode", mode, "--strain",
                                                         f"{strain:.3g}", "--central")
                row = {"n": a.n, "mu_prep": mu, "seed": a.seed, "mode": mode, "strain": f"{strain:.3g}",
                       "status": status, "linear_modulus_Pa": reference, "seconds": round(seconds, 3)}
                if result:
                    row.update(modulus_Pa=result["modulus"], central_modulus_Pa=result["central_modulus"],
                               steps=steps_of(result))
                else:
                    row["message"] = message
                rows.add(row)


def tolerance_scan(a):
    rows = Rows(f"{a.out}/tolerance.csv",
                ["n", "mu_prep", "seed", "which", "tolerance", "mode", "modulus_Pa", "zeta", "chi", "Z_star",
                 "preparation_steps", "preparation_seconds", "probe_steps", "probe_seconds", "status"],
                ["n", "mu_prep", "seed", "which", "tolerance", "mode"])
    tolerances = ["1e-2", "1e-3", "1e-4", "1e-5", "1e-6"]
    for mu in a.mu.split(","):
        # The preparation's tolerance, probed at the same tolerance; then the probe's, on the
        # packing prepared at the tightest.
        for which in ("preparation", "probe"):
            for tolerance in tolerances:
                prepared = tolerance if which == "preparation" else tolerances[-1]
                path, summary = pack(a.granmod, a.out, a.n, mu, a.seed, prepared)
                for mode in ("volume", "shear"):
                    if rows.done(n=a.n, mu_prep=mu, seed=a.seed, which=which, tolerance=tolerance, mode=mode):
                        continue
                    status, result, message, seconds = probe(a.granmod, path, "--mode", mode, "--tolerance", tolerance)
                    row = {"n": a.n, "mu_prep": mu, "seed": a.seed, "which": which, "tolerance": tolerance,
                           "mode": mode, "Z_star": summary["Z_star"], "preparation_steps": summary["steps"],
                           "preparation_seconds": summary["wall_seconds"], "probe_seconds": round(seconds, 3),
                           "status": status}
                    if result:
                        row.update(modulus_Pa=result["modulus"], zeta=result["zeta"]["mean_ratio"],
                                   chi=result["chi"]["mean_ratio"], probe_steps=steps_of(result))
                    rows.add(row)


def steps_of(result):
    steps = result["steps"]
    return sum(v for v in steps.values() if v) if isinstance(steps, dict) else steps


def size_scan(a):
    rows = Rows(f"{a.out}/size.csv",
                ["n", "mu_prep", "seed", "Z_star", "phi", "rattler_fraction", "bulk_Pa", "shear_12_Pa",
                 "bulk_linear_Pa", "shear_12_linear_Pa", "zeta_volume", "chi_volume", "zeta_shear", "chi_shear", "preparation_steps",
                 "preparation_seconds", "probe_seconds", "linear_seconds", "probe_tolerance"], ["n", "mu_prep", "seed"])
    for n in a.sizes.split(","):
        for mu in a.mu.split(","):
            for seed in a.seeds.split(","):
                if rows.done(n=n, mu_prep=mu, seed=seed):
                    continue
                path, summary = pack(a.granmod, a.out, n, mu, seed, threads=a.threads)
                row = {"n": n, "mu_prep": mu, "seed": seed, "Z_star": summary["Z_star"], "phi": summary["phi"],
                       "rattler_fraction": summary["rattler_fraction"], "preparation_steps": summary["steps"],
                       "preparation_seconds": summary["wall_seconds"], "probe_tolerance": a.probe_tolerance}
                probe_seconds = 0.0
                for mode, key in (("volume", "bulk_Pa"), ("shear", "shear_12_Pa")):
                    status, result, message, seconds = probe(a.granmod, path, "--mode", mode, "--threads", a.threads,
                                                             "--tolerance", a.probe_tolerance)
                    if status != 0:
                        sys.exit(f"probe {path} {mode}: {message}")
                    probe_seconds += seconds
                    row[key] = result["modulus"]
                    row[f"zeta_{mode}"] = result["zeta"]["mean_ratio"]
                    row[f"chi_{mode}"] = result["chi"]["mean_ratio"]
                status, linear, message, seconds = probe(a.granmod, path, "--linear", "--threads", a.threads)
                if status == 0:
                    row.update(bulk_linear_Pa=linear["bulk"], shear_12_linear_Pa=linear["shear_12"],
                               linear_seconds=round(seconds, 3))
                row["probe_seconds"] = round(probe_seconds, 3)
                rows.add(row)


def plot(a):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = a.out
    if os.path.exists(f"{out}/strain.csv"):
        rows = read_rows(f"{out}/strain.csv")
        figure, axes = plt.subplots(1, 2, figsize=(10, 4))
        for axis, mode in zip(axes, ("volume", "shear")):
            for mu, colour in zip(sorted({r["mu_prep"] for r in rows}), ("tab:blue", "tab:red")):
                sel = [r for r in rows if r["mode"] == mode and r["mu_prep"] == mu and r["status"] == "0"]
                x = [float(r["strain"]) for r in sel]
                for column, style in (("modulus_Pa", "o-"), ("central_modulus_Pa", "s--")):
                    y = [abs(float(r[column]) / float(r["linear_modulus_Pa"]) - 1) for r in sel]
                    axis.loglog(x, y, style, color=colour, label=f"mu_prep {mu}, {column.replace('_', ' ')}")
                # The floor: refused strains below the smallest measured one (large strains can fail too).
                smallest = min(x) if x else math.inf
                refused = [float(r["strain"]) for r in rows if r["mode"] == mode and r["mu_prep"] == mu
                           and r["status"] == "2" and float(r["strain"]) < smallest]
                if refused:
                    axis.axvline(max(refused), color=colour, linestyle=":", label=f"mu_prep {mu}: refused at and below")
            axis.set_xlabel("probe strain")
            axis.set_ylabel("|modulus / linear response - 1|")
            axis.set_title(f"{mode} probe")
        axes[0].legend(fontsize=7)
        figure.tight_layout()
        figure.savefig(f"{out}/strain.png", dpi=110)
    if os.path.exists(f"{out}/tolerance.csv"):
        rows = read_rows(f"{out}/tolerance.csv")
        figure, axes = plt.subplots(2, 2, figsize=(10, 7.5))
        for column, which in enumerate(("preparation", "probe")):
            for mu, colour in zip(sorted({r["mu_prep"] for r in rows}), ("tab:blue", "tab:red")):
                for mode, style in (("volume", "o-"), ("shear", "s--")):
                    sel = [r for r in rows if r["which"] == which and r["mu_prep"] == mu and r["mode"] == mode and r["modulus_Pa"]]
                    if not sel:
                        continue
                    x = [float(r["tolerance"]) for r in sel]
                    tightest = float(min(sel, key=lambda r: float(r["tolerance"]))["modulus_Pa"])
                    label = f"mu_prep {mu}, {mode}"
                    axes[0][column].semilogx(x, [float(r["modulus_Pa"]) / tightest for r in sel], style, color=colour, label=label)
                    axes[1][column].loglog(x, [float(r["zeta"]) for r in sel], style, color=colour, label=label)
            axes[0][column].set_ylabel("modulus / modulus at the tightest")
            axes[0][column].set_title(f"{which} balance tolerance")
            axes[1][column].set_ylabel("zeta (mean of ratios)")
            axes[1][column].set_xlabel(f"{which} balance tolerance" + (" (probed at the same)" if which == "preparation" else " (prepared at 1e-6)"))
        axes[0][0].legend(fontsize=7)
        figure.tight_layout()
        figure.savefig(f"{out}/tolerance.png", dpi=110)
    if os.path.exists(f"{out}/size.csv"):
        rows = read_rows(f"{out}/size.csv")
        figure, axes = plt.subplots(1, 2, figsize=(10, 4))
        for axis, key in zip(axes, ("bulk_Pa", "shear_12_Pa")):
            for mu, colour in zip(sorted({r["mu_prep"] for r in rows}), ("tab:blue", "tab:red")):
                stats = size_statistics(rows, mu, key)
                m_inf, _, slope = approach(stats)
                axis.errorbar([s[0] for s in stats], [s[1] / m_inf for s in stats], [s[3] / m_inf for s in stats],
                              fmt="o-", color=colour, capsize=3,
                              label=f"mu_prep {mu}: mean, standard error (M_inf {m_inf / 1e6:.4g} MPa)")
                n_line = [stats[0][0] * (stats[-1][0] / stats[0][0]) ** (k / 50) for k in range(51)]
                axis.plot(n_line, [(m_inf + slope / n) / m_inf for n in n_line], ":", color=colour)
            axis.set_xscale("log")
            axis.set_xlabel("N")
            name = key.removesuffix("_Pa")
            axis.set_ylabel(f"{name} modulus / fitted large-N value")
            axis.set_title(f"{name}: mean over seeds, approach M_inf + a / N (dotted)")
        axes[0].legend(fontsize=7)
        figure.tight_layout()
        figure.savefig(f"{out}/size.png", dpi=110)
        size_table(rows)


def approach(stats):
    """Weighted least squares of the means on M_inf + a / N (weights 1 / standard error^2; a size
    with one seed gets the largest standard error seen). Returns (M_inf, its standard error, a)."""
    errors = [s[3] for s in stats if s[3] == s[3]]
    fallback = max(errors) if errors else 1.0
    w = [1 / (s[3] if s[3] == s[3] else fallback) ** 2 for s in stats]
    x = [1 / s[0] for s in stats]
    y = [s[1] for s in stats]
    sw, sx, sy = sum(w), sum(wi * xi for wi, xi in zip(w, x)), sum(wi * yi for wi, yi in zip(w, y))
    sxx = sum(wi * xi * xi for wi, xi in zip(w, x))
    sxy = sum(wi * xi * yi for wi, xi, yi in zip(w, x, y))
    determinant = sw * sxx - sx * sx
    slope = (sw * sxy - sx * sy) / determinant
    intercept = (sy - slope * sx) / sw
    return intercept, math.sqrt(sxx / determinant), slope


def size_table(rows):
    """The finite-size table: per mu_prep, N and quantity, the mean over seeds, the standard
    deviation and standard error, and the mean's distance from the fitted large-N value."""
    print("| mu_prep | quantity | large-N value (M_inf + a/N) | " +
          " | ".join(f"N = {n:,}" for n in sorted({int(r['n']) for r in rows})) + " |")
    sizes = sorted({int(r["n"]) for r in rows})
    print("|---|---|---|" + "---|" * len(sizes))
    for mu in sorted({r["mu_prep"] for r in rows}):
        for key in ("bulk_Pa", "shear_12_Pa", "bulk_linear_Pa", "shear_12_linear_Pa", "Z_star", "zeta_volume", "zeta_shear",
                    "chi_volume", "chi_shear"):
            stats = size_statistics(rows, mu, key)
            if len(stats) < 2:
                continue
            m_inf, se, _ = approach(stats)
            cells = {s[0]: f"{s[1]:.4g} ({(s[1] / m_inf - 1) * 100:+.1f} %; " +
                           (f"sd {s[2] / s[1] * 100:.2g} %, {s[4]})" if s[4] > 1 else "one seed)")
                     for s in stats}
            print(f"| {mu} | {key} | {m_inf:.4g} ± {se:.2g} | " + " | ".join(cells.get(n, "") for n in sizes) + " |")
        # Cost: the mean over seeds (no large-N value).
        for key in ("preparation_steps", "preparation_seconds", "probe_seconds", "linear_seconds"):
            stats = {s[0]: s for s in size_statistics(rows, mu, key)}
            print(f"| {mu} | {key} (mean) | | " + " | ".join(f"{stats[n][1]:.4g}" if n in stats else "" for n in sizes) + " |")


def size_statistics(rows, mu, key):
    """(N, mean, standard deviation, standard error, count) of `key` over seeds, by N."""
    out = []
    for n in sorted({int(r["n"]) for r in rows if r["mu_prep"] == mu}):
        v = [float(r[key]) for r in rows if r["mu_prep"] == mu and int(r["n"]) == n and r[key]]
        mean = sum(v) / len(v)
        sd = math.sqrt(sum((x - mean) ** 2 for x in v) / (len(v) - 1)) if len(v) > 1 else float("nan")
        out.append((n, mean, sd, sd / math.sqrt(len(v)) if len(v) > 1 else float("nan"), len(v)))
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("scan", choices=["strain", "tolerance", "size", "plot"])
    parser.add_argument("granmod_or_out")
    parser.add_argument("out", nargs="?")
    parser.add_argument("--n", type=int, default=1000)
    parser.add_argument("--mu", default="0,0.3")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--sizes", default="500,1000,2000,5000")
    parser.add_argument("--seeds", default="1,2,3,4,5")
    parser.add_argument("--threads", default="1")
    parser.add_argument("--probe-tolerance", default="1e-5", help="the size scan's probe balance (probe --tolerance)")
    a = parser.parse_args()
    if a.scan == "plot":
        a.out = a.granmod_or_out
        return plot(a)
    a.granmod, a.out = a.granmod_or_out, a.out
    os.makedirs(a.out, exist_ok=True)
    {"strain": strain_scan, "tolerance": tolerance_scan, "size": size_scan}[a.scan](a)


if __name__ == "__main__":
    main()
