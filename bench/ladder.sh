#!/usr/bin/env bash
# Benchmark (not a test): the ladder of models on one packing, REPEATS times, with the median
# wall time of each rung and the ratio linear response / nonlinear probe.
#   bash bench/ladder.sh PACKING.json [THREADS=2] [REPEATS=3]
set -euo pipefail
file=${1:?usage: bench/ladder.sh PACKING.json [THREADS] [REPEATS]}
threads=${2:-2}
repeats=${3:-3}
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
granmod=${GRANMOD:-$root/build/release/granmod}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for r in $(seq "$repeats"); do
  # The conjugate-gradient mat-vec takes OpenMP's thread count; the probe takes --threads.
  OMP_NUM_THREADS=$threads "$granmod" probe "$file" --ladder --threads "$threads" --quiet --format json >"$work/$r.json"
done
/usr/bin/python3 - "$work" "$repeats" "$threads" <<'PY'
import json, statistics, sys
work, repeats, threads = sys.argv[1], int(sys.argv[2]), sys.argv[3]
runs = [json.load(open(f"{work}/{r + 1}.json")) for r in range(repeats)]
p = runs[0]["packing"]
print(f"N {p['particles']}, p {p['pressure']:.4g} Pa, Z* {p['Z_star']:.3f}, {threads} threads, "
      f"median of {repeats}; linear solver: {runs[0]['linear_response']['solver']}")
print(f"{'model':>18} {'bulk_MPa':>10} {'shear_MPa':>10} {'seconds':>10} {'bulk_err':>9} {'shear_err':>9}")
median = {}
for k, rung in enumerate(runs[0]["ladder"]):
    median[rung["model"]] = statistics.median(run["ladder"][k]["seconds"] for run in runs)
    print(f"{rung['model']:>18} {rung['bulk'] / 1e6:10.5g} {rung['shear'] / 1e6:10.5g} {median[rung['model']]:10.3g} "
          f"{rung['relative_error']['bulk']:9.3f} {rung['relative_error']['shear_iso']:9.3f}")
print(f"linear_response / nonlinear time: {median['linear_response'] / median['nonlinear']:.3g}")
lr = runs[0]["linear_response"]
stages = {k: statistics.median(run["linear_response"]["stage_seconds"][k] for run in runs) for k in lr["stage_seconds"]}
print(f"linear response: {lr['degrees_of_freedom']} degrees of freedom, iterations {lr['iterations']}, "
      f"residual {lr['residual']:.2g}, factor non-zeros {lr['factor_nonzeros']}, floppy {lr['floppy_modes']}, "
      f"negative modes excited {lr['negative_modes_excited']}, peak memory {lr['peak_memory_bytes'] / 1e9:.2f} GB; "
      "median seconds: " + ", ".join(f"{k} {v:.3g}" for k, v in stages.items()))
PY
