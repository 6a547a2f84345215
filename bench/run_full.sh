#!/usr/bin/env bash
# The full accuracy-vs-time run (about an hour on 2 cores) and the plots.
set -euo pipefail
cd "$(dirname "$0")/.."
B=${BUILD_DIR:-build}
OUT=bench/results
mkdir -p "$OUT"
"$B/bench/accuracy_vs_time" --scene scenes/cornell-glass/cornell-glass.gltf \
  --reference scenes/cornell-glass/reference.exr --regions scenes/cornell-glass/regions.json \
  --grid full --seeds 2 --out "$OUT/cornell-glass.csv"
"$B/bench/accuracy_vs_time" --scene scenes/cornell-empty/cornell-empty.gltf \
  --grid effects --seeds 3 --out "$OUT/cornell-empty-effects.csv"
python3 bench/plot.py "$OUT"
