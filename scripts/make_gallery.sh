#!/bin/sh
# docs/gallery.png: a contact sheet of every Khronos sample model that loads,
# rendered under its own lights or the default light, in name order (6 per
# row). The same code path as the SampleGallery test, at a larger size.
# Usage: scripts/make_gallery.sh [BUILD_DIR] [TILE_PIXELS]
set -eu
build=${1:-build}
tile=${2:-128}
here=$(cd "$(dirname "$0")/.." && pwd)
cmake --build "$build" -j2 --target validation_tests
PHOTONMAP_GALLERY_OUT="$here/docs/gallery.png" PHOTONMAP_GALLERY_TILE="$tile" \
  "$build/tests/validation/validation_tests" --gtest_filter='SampleGallery.*'
echo "wrote $here/docs/gallery.png"
