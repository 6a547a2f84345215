#!/usr/bin/env bash
# README command 2: build and run the test suites (library, validation, stress
# incl. slow, service, load, clients, browser, bench smoke) — about 10 minutes
# on 2 cores. The fuzzers and the ASan/UBSan rebuild (labels fuzz, sanitize)
# need their own clang/ASan builds; .ci/run runs them after this, or:
#   ./scripts/test.sh -L 'fuzz|sanitize'
# Extra arguments go to ctest and replace the default label filter.
set -euo pipefail
cd "$(dirname "$0")/.."
# The pytest suites run on a venv with PyPI OpenEXR when it can be made (EXR checks).
py_args=()
if py="$(./scripts/python-venv.sh build/pyvenv)"; then py_args=(-DPHOTONMAP_CLIENTS_PYTHON="$py"); fi
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release "${py_args[@]}"
cmake --build build -j"$(nproc)"
if [ "$#" -eq 0 ]; then set -- -LE 'fuzz|sanitize'; fi
ctest --test-dir build --output-on-failure --timeout 1800 "$@"
