#!/usr/bin/env bash
# Benchmark (not a test): what `granmod modes` costs beside the exact rung on the same packing,
# taking turns (the exact linear response, then the rigidity rank, the 20 lowest modes and the
# density of states, no-slip), so that the shared machine's changes of speed fall on all alike.
# Prints the median seconds of each and the counts that do not depend on the machine: degrees of
# freedom, constraints, rank, factor non-zeros, solves, factorisations, Chebyshev products.
#   bash bench/modes_cost.sh GRANMOD PACKING.json [RUNS=3] [THREADS=2]
set -euo pipefail
granmod=$1 packing=$2
runs=${3:-3} threads=${4:-2}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for k in $(seq "$runs"); do
  "$granmod" probe "$packing" --linear --threads "$threads" --format json >"$work/linear$k.json"
  "$granmod" modes "$packing" --law no-slip --count 0 --format json >"$work/rank$k.json"
  "$granmod" modes "$packing" --law no-slip --count 20 --threads "$threads" --format json \
    >"$work/modes$k.json"
  "$granmod" modes "$packing" --law no-slip --count 0 --density-of-states --threads "$threads" --format json \
    >"$work/dos$k.json"
done
# Parsed after all runs: a Python starting beside a run would take a core from it.
/usr/bin/python3 - "$work" "$runs" <<'PY'
import json, statistics, sys
work, runs = sys.argv[1], int(sys.argv[2])
load = lambda name, k: json.load(open(f"{work}/{name}{k}.json"))
median = lambda values: statistics.median(values)
linear = [load("linear", k) for k in range(1, runs + 1)]
rank = [load("rank", k)["readings"][0] for k in range(1, runs + 1)]
modes = [load("modes", k)["readings"][0]["modes"] for k in range(1, runs + 1)]
dos = [load("dos", k)["readings"][0]["density_of_states"] for k in range(1, runs + 1)]
t_linear = median([r["seconds"] for r in linear])
t_rank = median([r["seconds"] for r in rank])
t_modes = median([sum(m["seconds"].values()) for m in modes])
t_dos = median([d["seconds"] for d in dos])
b, m, d = rank[0]["backbone"], modes[0], dos[0]
print(f"exact rung {t_linear:.3g} s (factor non-zeros {linear[0]['factor_nonzeros']:.3g}, "
      f"{linear[0]['iterations']} iterations)")
print(f"rank {t_rank:.3g} s = {t_rank / t_linear:.2f}x ({b['constraints']} x {b['degrees_of_freedom']} on the "
      f"backbone, rank {b['rank']}, {b['mechanisms']} mechanisms)")
print(f"20 modes {t_modes:.3g} s = {t_modes / t_linear:.2f}x ({m['degrees_of_freedom']} dofs, "
      f"factor non-zeros {m['factor_nonzeros']:.3g}, {m['factorisations']} factorisations, "
      f"{m['operator_applications']} solves, {m['negative']} negative)")
print(f"D(omega) {t_dos:.3g} s = {t_dos / t_linear:.2f}x ({d['matrix_products']} products of 16 vectors, "
      f"{d['factorisations']} factorisations for its lower edge; omega* {d['omega_star_rad_per_s']} rad/s)")
PY
