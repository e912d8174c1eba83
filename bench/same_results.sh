#!/usr/bin/env bash
# Check (not a test): two granmod binaries, A (before a change) and B (after), make the same
# packings (300 and 2,000 spheres, mu_prep 0 and 0.3, 100 kPa, seed 1) and give the same
# volume and shear probes, linear response and ladder on them, bit for bit. Wall times, rates
# and the version are left out of the comparison; everything else must be equal.
#   bash bench/same_results.sh A B [WORKDIR] [THREADS=1]
# PROBE_TOLERANCE=T passes --tolerance T to every probe (for binaries whose default differs);
# IGNORE=KEY,KEY leaves those keys out too (provenance a change added, say).
set -euo pipefail
a=$1 b=$2
work=${3:-$(mktemp -d)} threads=${4:-1}
tolerance=()
[ -n "${PROBE_TOLERANCE:-}" ] && tolerance=(--tolerance "$PROBE_TOLERANCE")
mkdir -p "$work"
for n in 300 2000; do
  for mu in 0 0.3; do
    for side in a b; do
      bin=$a; [ "$side" = b ] && bin=$b
      p="$work/$side-n$n-mu$mu"
      "$bin" pack --n "$n" --p0 1e5 --mu-prep "$mu" --seed 1 --threads "$threads" --out "$p.json" --format json >"$p.pack.json"
      "$bin" probe "$p.json" --mode volume "${tolerance[@]}" --threads "$threads" --format json >"$p.volume.json"
      "$bin" probe "$p.json" --mode shear "${tolerance[@]}" --threads "$threads" --format json >"$p.shear.json"
      "$bin" probe "$p.json" --linear --threads "$threads" --format json >"$p.linear.json"
      "$bin" probe "$p.json" --ladder "${tolerance[@]}" --threads "$threads" --format json >"$p.ladder.json" 2>/dev/null
    done
    echo "n $n mu_prep $mu: done" >&2
  done
done
/usr/bin/python3 - "$work" "${IGNORE:-}" <<'PY'
import glob, json, os, sys
work = sys.argv[1]
timing = ("seconds", "per_second", "granmod_version", "file", "peak_memory_bytes", "factor_peak_bytes")
ignored = set(filter(None, sys.argv[2].split(",")))
def strip(x):
    if isinstance(x, dict):
        return {k: strip(v) for k, v in x.items() if not any(t in k for t in timing) and k not in ignored}
    if isinstance(x, list):
        return [strip(v) for v in x]
    return x
differ = 0
files = sorted(glob.glob(os.path.join(work, "a-*.json")))
for fa in files:
    fb = fa.replace(os.sep + "a-", os.sep + "b-")
    same = strip(json.load(open(fa))) == strip(json.load(open(fb)))
    differ += not same
    print(("same   " if same else "DIFFER ") + os.path.basename(fa)[2:])
print(f"{len(files) - differ} of {len(files)} outputs the same")
sys.exit(1 if differ else 0)
PY
