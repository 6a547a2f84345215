#!/usr/bin/env bash
# The library and stress suites once under AddressSanitizer + UBSan: a
# separate configure (build-asan) with PHOTONMAP_SANITIZE=ON that builds only
# libphotonmap, library_tests and stress_tests, then runs both. Any ASan
# report or UBSan runtime error fails the run.
#   SANITIZE_BUILD_DIR  build directory (default <repo>/build-asan)
#   SANITIZE_JOBS       parallel compile jobs (default 2)
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
BUILD="${SANITIZE_BUILD_DIR:-$ROOT/build-asan}"
JOBS="${SANITIZE_JOBS:-2}"

cmake -S "$ROOT" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPHOTONMAP_SANITIZE=ON \
  -DPHOTONMAP_BUILD_SERVICE=OFF -DPHOTONMAP_BUILD_BENCH=OFF -DPHOTONMAP_BUILD_TESTS=ON >/dev/null
cmake --build "$BUILD" -j"$JOBS" --target library_tests stress_tests

# Leaks of the Embree/TBB singletons at exit are not the code under test.
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=0:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1}"
# GCC's UBSan recovers by default: halt on the first report instead.
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"

echo "sanitize: library_tests"
"$BUILD/tests/library/library_tests"
# The 10-million-photon case measures memory and time, both of which ASan's
# allocator and checks change: it runs in the plain build only.
echo "sanitize: stress_tests"
"$BUILD/tests/stress/stress_tests" --gtest_filter='-PhotonMemorySlow.*'
echo "sanitize: no ASan or UBSan report"
