#!/usr/bin/env bash
# The full accuracy-vs-time run and its plots on cornell-glass (about 9 min on this 2-core
# machine at load 7-9, 19 Dec; CPU s / 2 is the time it reports).
# One-knob sweeps (around the library's defaults = the default preset) run once; the
# joint ladder and the three quality presets with 3 seeds. Mitsuba 3's curve in
# error_vs_time.png is read from bench/run_side_by_side.sh's results when present.
set -euo pipefail
cd "$(dirname "$0")/.."
B=${BUILD_DIR:-build}
OUT=${OUT:-bench/results}
mkdir -p "$OUT"
args=(--scene scenes/cornell-glass/cornell-glass.gltf --reference scenes/cornell-glass/reference.exr
      --regions scenes/cornell-glass/regions.json --grid full --out "$OUT/cornell-glass.csv")
rm -f "$OUT/cornell-glass.csv"
"$B/bench/accuracy_vs_time" "${args[@]}" --append --seeds 3 --sweeps ladder,quality
"$B/bench/accuracy_vs_time" "${args[@]}" --append --seeds 1 \
  --sweeps global_photons,caustic_photons,caustic_k,caustic_radius,gather_rays,spp
"$B/bench/accuracy_vs_time" --scene scenes/cornell-empty/cornell-empty.gltf \
  --grid effects --seeds 3 --out "$OUT/cornell-empty-effects.csv"
/usr/bin/python3 bench/plot.py "$OUT"
