#!/usr/bin/env bash
# The benchmark: builds pcm in Release and runs tests/bench/simplify_bench.cc on the bunny at
# 1 M and 10 M points (or the sizes given as arguments). Prints a table with the figures.
set -euo pipefail
cd "$(dirname "$0")/../.."
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build --target pcm_bench >/dev/null
exec build/tests/bench/pcm_bench "$@"
