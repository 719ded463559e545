#!/usr/bin/env bash
# Installs, with apt-get, whatever pcm needs to build and test that is not yet on this machine.
# Idempotent: a second run installs nothing. Works on a fresh minimal Debian 12 and in a Dockerfile.
set -euo pipefail

packages=(
  ca-certificates g++ cmake ninja-build pkg-config
  libeigen3-dev libtbb-dev libspdlog-dev libfmt-dev libcli11-dev
  libnanoflann-dev libfast-float-dev nlohmann-json3-dev libpng-dev
  libgtest-dev libgmock-dev libdraco-dev libcgal-dev
  libgrpc++-dev libprotobuf-dev protobuf-compiler protobuf-compiler-grpc
  openssl python3 python3-yaml
  clang libclang-rt-14-dev
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: everything is installed"
  exit 0
fi

sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install-deps: done"
