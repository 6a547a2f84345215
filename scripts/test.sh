#!/usr/bin/env bash
# README command 2: build and run every test suite (library, validation,
# service, clients, browser, stress). Extra arguments go to ctest, e.g. -L library.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
ctest --test-dir build --output-on-failure --timeout 900 "$@"
