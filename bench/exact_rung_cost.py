#!/usr/bin/python3
"""The exact rung against the nonlinear probes, side by side in one process (issue 43).

For each packing: the volume and shear probes (F and B each, what a sweep's probe_seconds
holds), the linear response with the automatic solver, and once the factor (cholmod-minres) for
its moduli; medians of three runs, with the machine-independent counts beside them.

    PYTHONPATH=build/test/python /usr/bin/python3 bench/exact_rung_cost.py THREADS PACKING...
"""
import statistics
import sys
import time

import granmod


def timed(call):
    start = time.perf_counter()
    result = call()
    return time.perf_counter() - start, result


def main():
    threads = int(sys.argv[1])
    print("| packing | probes s | probe steps | auto s | iterations | auto / probes | factor s |"
          " bulk vs factor | shear_iso vs factor |")
    print("|---|---|---|---|---|---|---|---|---|")
    for path in sys.argv[2:]:
        packing = granmod.read_packing(path)
        probe_times, auto_times = [], []
        for _ in range(3):
            seconds, volume = timed(lambda: granmod.probe(packing, mode="volume", threads=threads))
            more, shear = timed(lambda: granmod.probe(packing, mode="shear", threads=threads))
            probe_times.append(seconds + more)
            seconds, automatic = timed(lambda: granmod.linear_response(packing, threads=threads))
            auto_times.append(seconds)
        factor_seconds, factor = timed(
            lambda: granmod.linear_response(packing, solver="cholmod-minres", threads=threads))
        steps = sum(r["steps"][s] for r in (volume, shear) for s in ("F", "B"))
        probes, auto = statistics.median(probe_times), statistics.median(auto_times)
        kind = "CG" if "conjugate gradients," in automatic["solver"] else "factor"
        print(f"| {path.rsplit('/', 1)[-1]} | {probes:.3f} | {steps} | {auto:.3f} ({kind}) |"
              f" {automatic['iterations']} | {auto / probes:.2f} | {factor_seconds:.2f} |"
              f" {automatic['bulk'] / factor['bulk'] - 1:.1e} |"
              f" {automatic['shear_iso'] / factor['shear_iso'] - 1:.1e} |", flush=True)


if __name__ == "__main__":
    main()
