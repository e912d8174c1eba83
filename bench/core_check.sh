#!/usr/bin/env bash
# Benchmark helper (not a test): are the machine's two cores alike right now? Per core
# (taskset), REPEATS times in turn: a short one-thread `granmod advance` on PACKING, an
# interpreter loop that touches almost no memory (throughput-bound) and a compiled chain of
# dependent multiply-adds (latency-bound). On this project's virtual machines one core often
# runs the first two at 0.5-0.8 of the other's rate for minutes (which core flips) while the
# chain runs alike on both: the slow core shares its execution resources with something outside
# the guest (most likely the other hardware thread of its physical core); its clock is the
# same. That caps every 2-core run (bench/README.md).
#   bash bench/core_check.sh PACKING.json [REPEATS=3] [STEPS=1000]
set -euo pipefail
packing=$1
repeats=${2:-3}
steps=${3:-1000}
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
granmod=${GRANMOD:-$root/build/release/granmod}
dem_rate() {  # CORE: particle-steps per second
  taskset -c "$1" "$granmod" advance "$packing" --steps "$steps" --threads 1 --format json --quiet \
    | /usr/bin/python3 -c 'import json, sys; print("%.4g" % json.load(sys.stdin)["particle_steps_per_second"])'
}
loop_rate() {  # CORE: loop iterations per second over one second
  taskset -c "$1" /usr/bin/python3 -c '
import time
n, x, start = 0, 1.0, time.perf_counter()
while time.perf_counter() - start < 1.0:
    for _ in range(10000):
        x = x * 1.0000001 + 1e-9
    n += 10000
print("%.4g" % (n / (time.perf_counter() - start)))'
}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"${CXX:-c++}" -O2 -x c++ -o "$work/chain" - <<'CPP'
#include <chrono>
#include <cstdio>
int main() {  // one second of x = x * a + b, each step waiting for the one before
  volatile double x = 1.0;
  const auto start = std::chrono::steady_clock::now();
  long n = 0;
  double seconds = 0.0;
  while (seconds < 1.0) {
    for (int i = 0; i < 10000; ++i) x = x * 1.0000001 + 1e-9;
    n += 10000;
    seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  std::printf("%.4g\n", n / seconds);
}
CPP
echo "repeat core DEM(particle-steps/s) loop(iterations/s) chain(multiply-adds/s)"
for k in $(seq "$repeats"); do
  for core in 0 1; do
    echo "$k $core $(dem_rate "$core") $(loop_rate "$core") $(taskset -c "$core" "$work/chain")"
  done
done
