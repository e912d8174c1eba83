#!/usr/bin/env bash
# Fuzzes the readers (bench/fuzz/fuzz_readers.cpp) with libFuzzer for SECONDS (default 300):
# builds build/fuzz with Debian's clang under AddressSanitizer + UBSan, seeds from
# tests/fuzz_corpus (the first byte of each input picks the reader: 0 packing file, 1 force
# column, 2 LAMMPS data file, 3 dump custom, 4 dump local, 5 x y z r table), and keeps what it
# finds in build/fuzz/corpus. A finding stops the run with the input saved as crash-* there.
#   bash bench/fuzz.sh 600
set -euo pipefail
seconds=${1:-300}
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
for package in clang libclang-rt-dev libomp-dev; do
  dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" || missing="${missing:-} $package"
done
if [ -n "${missing:-}" ]; then
  sudo=""; [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get install -y -qq --no-install-recommends $missing >&2
fi
build=$root/build/fuzz
CC=clang CXX=clang++ cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGRANMOD_FUZZ=ON \
  -DGRANMOD_BUILD_TESTS=OFF -DGRANMOD_BUILD_PYTHON=OFF >/dev/null
cmake --build "$build" -j "$(nproc)" --target granmod_fuzz_readers >&2
mkdir -p "$build/corpus"
cp -n "$root"/tests/fuzz_corpus/* "$build/corpus/" 2>/dev/null || true
cd "$build"
bench/granmod_fuzz_readers -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
  -print_final_stats=1 corpus 2>&1 | tail -25
