#!/usr/bin/env bash
# Set-up command 2: installs what is missing, builds everything with warnings as errors, runs the
# whole test suite, then the core tests once more under AddressSanitizer and UBSan, then every fuzz
# target for 60 s.
set -euo pipefail
cd "$(dirname "$0")/.."
./deploy/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DPCM_WERROR=ON
cmake --build build
ctest --test-dir build --output-on-failure

core_tests='^(base|codec|io|octree|tiles|sampling|features|simplify|refine|compare|render|pipeline)_test$'
# The sanitizer tree is built by clang, which compiles it in two thirds of g++'s time and runs its
# tests faster too, as the fuzz targets' tree below is.
cmake -S . -B build-sanitize -G Ninja -DCMAKE_BUILD_TYPE=Release -DPCM_SANITIZE=ON -DPCM_WERROR=ON \
  -DCMAKE_CXX_COMPILER=clang++
cmake --build build-sanitize --target base_test codec_test io_test octree_test tiles_test sampling_test features_test \
  simplify_test refine_test compare_test render_test pipeline_test
# Under the sanitizers (at -O1) the suite runs two tests at a time, without the sweeps that repeat
# code paths the other tests cover over whole models (a rate sweep, the round trips, hundreds of
# refined tiles, the million-point comparisons): each costs minutes there and finds nothing the
# rest does not.
export GTEST_FILTER='-*RateSweepLandsWithinOnePoint*:*RoundTripTest.*:EdgeQualityTest.*:SurfacePointsTest.*:CompareTest.*AtOneMillionPoints:TiledRefineJobTest.HundredsOfTiles*'
ctest --test-dir build-sanitize -R "$core_tests" --output-on-failure -j 2

# libFuzzer, with ASan and UBSan under clang: every target 60 s from its seeds, two at a time
# (tests/fuzz/README.md). Exits 1 when one finds a crash, a leak, an OOM or a slow unit.
tests/fuzz/run.sh 60
