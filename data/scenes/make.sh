#!/usr/bin/env bash
# data/scenes (issue 43): two sizes 50:50 by number (one number-mean diameter, 0.2 mm) at size
# ratio 1, 1.4, 2, 3, x mu_prep 0 and 0.3, 100 kPa, 2,000 glass spheres, seeds 1-3: one sweep
# per ratio (probes and the ladder on every packing), then scenes.csv and the figure.
#   bash data/scenes/make.sh [WORK=data/scenes/sweeps] [JOBS=2]
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../.." && pwd)
granmod=${GRANMOD:-$root/build/release/granmod}
work=${1:-$here/sweeps}
jobs=${2:-2}
for ratio in 1 1.4 2 3; do
  sizes=(--sizes two --size-ratio "$ratio")
  [ "$ratio" = 1 ] && sizes=()
  "$granmod" sweep --n 2000 --mu-prep 0,0.3 --p0 1e5 --seeds 1,2,3 "${sizes[@]}" --jobs "$jobs" --progress \
    --out "$work/ratio_$ratio"
done
/usr/bin/python3 "$here/tabulate.py" "$work" "$here"
