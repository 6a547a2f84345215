#!/usr/bin/env bash
# photonmap vs Mitsuba 3, side by side on this machine, on every scene with an
# independent reference (cornell-glass, cornell-glossy, cornell-plastic,
# cornell-submerged), and spot-glossy's self-convergence curve; CSVs and plots
# in bench/results/.
# About 33 CPU-minutes (~17 min on a quiet 2-core machine). Needs
# `pip install mitsuba==3.9.1` for python3 and matplotlib for /usr/bin/python3.
set -euo pipefail
cd "$(dirname "$0")/.."
B=${BUILD_DIR:-build}
OUT=${OUT:-bench/results}
PY=${PYTHON:-python3}
mkdir -p "$OUT"
cmake --build "$B" -j2 --target accuracy_vs_time photonmap_cli
echo "load before: $(uptime)"
"$PY" bench/side_by_side.py --build "$B" --out "$OUT" "$@"
/usr/bin/python3 bench/plot_side_by_side.py "$OUT"
# spot-glossy has no independent reference (Mitsuba's spot falloff is not
# glTF's): its curve is against a long photonmap render of itself.
"$B/libphotonmap/photonmap" render scenes/spot-glossy/spot-glossy.gltf --width 256 --height 256 --spp 100 \
  --gather-rays 8 --global-photons 1000000 --caustic-photons 10000000 --out "$OUT/spot-glossy-self-reference.exr" \
  --no-png --quiet
"$B/bench/accuracy_vs_time" --scene scenes/spot-glossy/spot-glossy.gltf \
  --reference "$OUT/spot-glossy-self-reference.exr" --width 256 --grid full --sweeps ladder --seeds 1 \
  --out "$OUT/spot-glossy.csv"
rm -f "$OUT/spot-glossy-self-reference.exr"
echo "load after: $(uptime)"
/usr/bin/python3 bench/plot.py "$OUT" > /dev/null
