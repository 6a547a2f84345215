#!/usr/bin/env bash
# The full accuracy-vs-time run and its plots (about 30 min on a quiet 2-core machine).
# One-knob sweeps run once; the ladder (whose rungs 2, 4, 6 are the presets) with 3 seeds.
set -euo pipefail
cd "$(dirname "$0")/.."
B=${BUILD_DIR:-build}
OUT=${OUT:-bench/results}
mkdir -p "$OUT"
args=(--scene scenes/cornell-glass/cornell-glass.gltf --reference scenes/cornell-glass/reference.exr
      --regions scenes/cornell-glass/regions.json --grid full --out "$OUT/cornell-glass.csv")
rm -f "$OUT/cornell-glass.csv"
"$B/bench/accuracy_vs_time" "${args[@]}" --append --seeds 3 --sweeps ladder
"$B/bench/accuracy_vs_time" "${args[@]}" --append --seeds 1 \
  --sweeps global_photons,caustic_photons,caustic_k,caustic_radius,gather_rays,spp
"$B/bench/accuracy_vs_time" --scene scenes/cornell-empty/cornell-empty.gltf \
  --grid effects --seeds 3 --out "$OUT/cornell-empty-effects.csv"
/usr/bin/python3 bench/plot.py "$OUT"
