#!/usr/bin/env bash
# The benchmark: builds pcm in Release, then runs tests/bench/simplify_bench.cc (simplify, in
# process and through the server, then the tiled engine's scale series) and
# tests/bench/refine_bench.cc (refine and compare) on the bunny, then tests/bench/codec_bench.cc
# (the .pcmz codec's rate-distortion and speed against Draco on the bunny, fandisk and kitten at
# 1 M points; it takes no arguments), then tests/bench/quality_bench.cc (pcm's compact cloud
# against PCL's and CGAL's simplifiers at its point count on the fandisk, bunny, coupling and
# armadillo at 1 M points and rates 2 to 20 %; no arguments either). Prints tables with the
# figures.
#
#   ./tests/bench/run.sh [POINTS...] [--scale POINTS,POINTS,...] [--scale-only]
#
# POINTS: the sizes of the simplify and refine tables (default 1000000 10000000).
# --scale: the sizes of the scale series, `pcm simplify --memory-limit 512M` (default
#   1000000,10000000,50000000); it ends with 10 M points as one tile against tiles.
# --scale-only: of simplify_bench, only the scale series (refine_bench still runs).
# Both benches get the same arguments. Sampled inputs are kept in $TMPDIR/pcm-bench-inputs
# (730 MB for the defaults; remove it to resample). About 4 minutes besides the build on the
# 2-core development machine (measured under a load of 3 to 4); the quality bench takes about 7
# more (402 s at a load of 1, 441 s at 4).
set -euo pipefail
cd "$(dirname "$0")/../.."
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build --target pcm_bench pcm_refine_bench pcm_codec_bench pcm_quality_bench >/dev/null
# Each exits non-zero when a job fails or a figure misses its target (pcm_bench: 1 and 2); run
# all, then report that.
status=0
build/tests/bench/pcm_bench "$@" || status=1
echo
build/tests/bench/pcm_refine_bench "$@" || status=1
echo
build/tests/bench/pcm_codec_bench || status=1
echo
build/tests/bench/pcm_quality_bench || status=1
exit "$status"
