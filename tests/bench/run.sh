#!/usr/bin/env bash
# The benchmark: builds pcm in Release, then runs tests/bench/simplify_bench.cc (simplify, in
# process and through the server) and tests/bench/refine_bench.cc (refine and compare) on the
# bunny at 1 M and 10 M points (or the sizes given as arguments). Prints tables with the figures.
set -euo pipefail
cd "$(dirname "$0")/../.."
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build --target pcm_bench pcm_refine_bench >/dev/null
# Each exits 1 when a figure misses its target; run both, then report that.
status=0
build/tests/bench/pcm_bench "$@" || status=1
echo
build/tests/bench/pcm_refine_bench "$@" || status=1
exit "$status"
