#!/usr/bin/env bash
# Set-up command 1: installs what is missing, builds pcm, samples the bundled Stanford bunny at
# 1 M points and simplifies it to 10 %, printing the summary. Leaves out/bunny-10.ply.
set -euo pipefail
cd "$(dirname "$0")/.."
./deploy/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build --target pcm
mkdir -p out
build/client/pcm sample tests/data/bunny.off out/bunny-1m.ply --points 1000000 --seed 1
build/client/pcm simplify out/bunny-1m.ply out/bunny-10.ply --rate 0.1
build/client/pcm info out/bunny-10.ply
