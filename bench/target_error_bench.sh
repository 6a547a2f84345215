#!/usr/bin/env bash
# target_error against the presets on cornell-glass (docs/cost-model.md):
# the default preset's frame, and a frame that starts from the preview
# preset's render settings on the same (default) maps and adds rounds until
# its estimated RMSE is at most 0.03. Prints each one's render time, its
# own error estimate and its RMSE against the reference, raw and net of the
# reference's residual (0.009).
#   bench/target_error_bench.sh [build] [target]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
target=${2:-0.03}
scene=scenes/cornell-glass/cornell-glass.gltf
ref=scenes/cornell-glass/reference.exr
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
run() {
  local name=$1
  shift
  "$build/libphotonmap/photonmap" render "$scene" --out "$tmp/$name.exr" --no-png --reference "$ref" "$@" 2> "$tmp/$name.err" > "$tmp/$name.out"
  local render rmse est rule
  render=$(awk '/render total/ {print $3}' "$tmp/$name.err")
  rmse=$(awk '/^rmse/ {print $2}' "$tmp/$name.out")
  est=$(sed -n 's/^error estimate: rmse \([0-9.]*\).*/\1/p' "$tmp/$name.err")
  rule=$(sed -n 's/.*stopped by \([a-z_]*\).*/\1/p' "$tmp/$name.err")
  python3 -c "import math; r=$rmse; print(f'{\"$name\":14s} render {float(\"$render\"):6.2f} s  estimate $est  rmse raw {r:.4f} net {math.sqrt(max(0, r*r-0.009**2)):.4f}  stopped by $rule')"
}
run preview --quality preview
run default --quality default
run target --quality default --spp 1 --set max_spp=5 --set adaptive_error=0.04 --gather-rays 2 --target-error "$target"
