#!/usr/bin/env bash
# Benchmark (not a test): the linear response's cost as N grows, for the default solver
# (cholmod-minres) and for conjugate gradients, on packings of 2,500, 10,000, 40,000 and 80,000
# spheres (mu_prep 0.3, 100 kPa, seed 1; 40,000 and 80,000 are 2 x 2 x 2 tiles of the 5,000- and
# 10,000-sphere packings, bench/tile_packing.py). Per N and solver: seconds per stage, iterations,
# factor non-zeros and flops, peak memory, the moduli; then the fitted exponent of time (and of
# the factor's size) against N, and where a 24 GiB machine runs out.
#   bash bench/linear_scaling.sh WORKDIR [THREADS=2] [CG_MAX_N=80000]
# WORKDIR keeps the packings between runs (made once, minutes for the 10,000-sphere one).
set -euo pipefail
work=${1:?usage: bench/linear_scaling.sh WORKDIR [THREADS] [CG_MAX_N]}
threads=${2:-2}
cg_max_n=${3:-80000}
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
granmod=${GRANMOD:-$root/build/release/granmod}
mkdir -p "$work"

for n in 2500 5000 10000; do
  [ -f "$work/p$n.json" ] || "$granmod" pack --n "$n" --p0 1e5 --mu-prep 0.3 --seed 1 --threads "$threads" \
    --out "$work/p$n.json" >"$work/p$n.log"
done
[ -f "$work/p40000.json" ] || /usr/bin/python3 "$root/bench/tile_packing.py" "$work/p5000.json" "$work/p40000.json" 2
[ -f "$work/p80000.json" ] || /usr/bin/python3 "$root/bench/tile_packing.py" "$work/p10000.json" "$work/p80000.json" 2

for n in 2500 10000 40000 80000; do
  for solver in cholmod-minres cg; do
    if [ "$solver" = cg ] && [ "$n" -gt "$cg_max_n" ]; then continue; fi
    echo "linear_scaling: N $n, $solver" >&2
    # CG's mat-vec takes OpenMP's thread count; the factorisation takes --threads (OpenBLAS).
    OMP_NUM_THREADS=$threads "$granmod" probe "$work/p$n.json" --linear --solver "$solver" --threads "$threads" \
      --format json >"$work/linear_${n}_$solver.json"
  done
done

/usr/bin/python3 - "$work" "$threads" <<'PY'
import glob, json, math, os, sys
import numpy as np
work, threads = sys.argv[1], sys.argv[2]
rows = []
for path in sorted(glob.glob(os.path.join(work, "linear_*_*.json"))):
    n, solver = os.path.basename(path)[len("linear_"):-len(".json")].split("_", 1)
    d = json.load(open(path))
    rows.append((int(n), solver, d))
rows.sort(key=lambda r: (r[1], r[0]))
print(f"linear response, {threads} threads (OpenBLAS for the factorisation, OpenMP for the CG mat-vec)")
print(f"{'N':>6} {'solver':>15} {'dof':>7} {'seconds':>8} {'assemble':>8} {'order':>6} {'factor':>7} {'solve':>7} "
      f"{'iter':>6} {'factor_nnz':>10} {'GFlop':>7} {'peak_GB':>7} {'bulk_MPa':>9} {'shear_MPa':>9}")
for n, solver, d in rows:
    s = d["stage_seconds"]
    nnz = d["factor_nonzeros"]
    flops = d.get("factor_flops")
    print(f"{n:>6} {solver:>15} {d['degrees_of_freedom']:>7} {d['seconds']:8.2f} {s['assemble']:8.2f} {s['order']:6.2f} "
          f"{s['factor']:7.2f} {s['solve']:7.2f} {d['iterations']:>6} {(nnz or 0):10.3g} {(flops or 0) / 1e9:7.1f} "
          f"{d['peak_memory_bytes'] / 1e9:7.2f} {d['bulk'] / 1e6:9.5g} {d['shear_iso'] / 1e6:9.5g}")

def exponent(xs, ys):
    return np.polyfit(np.log(xs), np.log(ys), 1)

print()
for solver in ("cholmod-minres", "cg"):
    pts = [(n, d) for n, s, d in rows if s == solver]
    if len(pts) < 2:
        continue
    ns = [n for n, _ in pts]
    slope, _ = exponent(ns, [d["seconds"] for _, d in pts])
    line = f"{solver}: time ~ N^{slope:.2f}"
    if solver == "cholmod-minres":
        s_nnz, c_nnz = exponent(ns, [d["factor_nonzeros"] for _, d in pts])
        s_mem, c_mem = exponent(ns, [d["peak_memory_bytes"] for _, d in pts])
        s_fl, _ = exponent(ns, [d["factor_flops"] for _, d in pts])
        limit = math.exp((math.log(24 * 2**30) - c_mem) / s_mem)
        line += (f", factor non-zeros ~ N^{s_nnz:.2f}, flops ~ N^{s_fl:.2f}, peak memory ~ N^{s_mem:.2f}; "
                 f"24 GiB reached near N = {limit:.3g} (extrapolated)")
    print(line)
PY
