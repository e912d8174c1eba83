#!/usr/bin/env bash
# Benchmark (not a test): the clean Release build (library, tool, tests, benchmarks, Python
# module) of each given commit from fresh clones, on JOBS cores, ROUNDS times with the commits
# alternating (A B A B ...: a machine that slows down mid-run slows every commit alike). Per
# build: the wall time and the compiler's CPU time (user + system of every process, which is
# steadier on a shared machine); at the end the median of each per commit.
#   bash bench/build_time.sh COMMIT [COMMIT ...]    (JOBS=2, ROUNDS=3, GENERATOR=Ninja by default;
#                                                   GENERATOR="Unix Makefiles" for Make)
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
jobs=${JOBS:-2}
rounds=${ROUNDS:-3}
generator=${GENERATOR:-Ninja}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
results="$work/results"
for commit in "$@"; do
  git clone -q "$repo" "$work/$commit"
  git -C "$work/$commit" checkout -q "$commit"
done
for round in $(seq "$rounds"); do
  for commit in "$@"; do
    dir="$work/$commit"
    rm -rf "$dir/build"
    cmake -G "$generator" -S "$dir" -B "$dir/build" -DCMAKE_BUILD_TYPE=Release >/dev/null
    # bash's time: wall, then user and system CPU of the build and every child it waited for.
    { TIMEFORMAT='%R %U %S'; time cmake --build "$dir/build" -j "$jobs" >"$dir/build.log" 2>&1; } 2>"$work/time"
    read -r wall user system <"$work/time"
    units=$(grep -c "Building CXX object" "$dir/build.log" || true)
    cpu=$(echo "$user + $system" | bc)
    printf '%s round %s: %.1f s wall, %.1f s CPU, %s translation units, %s cores, %s\n' \
      "$commit" "$round" "$wall" "$cpu" "$units" "$jobs" "$generator"
    echo "$commit $wall $cpu" >>"$results"
  done
done
median() { sort -g | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'; }
for commit in "$@"; do
  wall=$(awk -v c="$commit" '$1 == c {print $2}' "$results" | median)
  cpu=$(awk -v c="$commit" '$1 == c {print $3}' "$results" | median)
  printf '%s median of %s: %.1f s wall, %.1f s CPU\n' "$commit" "$rounds" "$wall" "$cpu"
done
