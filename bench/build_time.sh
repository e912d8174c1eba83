#!/usr/bin/env bash
# Benchmark (not a test): the clean Release build (library, tool, tests, benchmarks, Python
# module) of each given commit, one after the other, from fresh clones, on JOBS cores.
#   bash bench/build_time.sh COMMIT [COMMIT ...]    (JOBS=2 by default; set JOBS to change)
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
jobs=${JOBS:-2}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for commit in "$@"; do
  dir="$work/$commit"
  git clone -q "$repo" "$dir"
  git -C "$dir" checkout -q "$commit"
  cmake -S "$dir" -B "$dir/build" -DCMAKE_BUILD_TYPE=Release >/dev/null
  start=$(date +%s.%N)
  cmake --build "$dir/build" -j "$jobs" >"$dir/build.log" 2>&1
  end=$(date +%s.%N)
  units=$(grep -c "Building CXX object" "$dir/build.log" || true)
  printf '%s: %.1f s, %s translation units, %s cores\n' "$commit" "$(echo "$end - $start" | bc)" "$units" "$jobs"
done
