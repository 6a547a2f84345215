#!/usr/bin/env bash
# README command 1: install the Debian 12 packages, build everything, and
# render the Cornell box shipped in scenes/ to out/cornell-glass.{exr,png}.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
mkdir -p out
./build/libphotonmap/photonmap render scenes/cornell-glass/cornell-glass.gltf \
  --out out/cornell-glass.exr --png out/cornell-glass.png \
  --reference scenes/cornell-glass/reference.exr --regions scenes/cornell-glass/regions.json
