#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (-fsanitize=fuzzer,address,undefined)
# in a separate configure, seeds their corpora and runs each for a bounded
# time; fails on any crash, sanitizer report or broken contract.
#   FUZZ_SECONDS    seconds per fuzzer (default 60: the CI smoke run)
#   FUZZ_BUILD_DIR  build directory (default <repo>/build-fuzz)
#   FUZZ_JOBS       parallel compile jobs (default 2)
# Exit 77 (CTest: skipped) when clang is not installed.
set -uo pipefail
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
BUILD="${FUZZ_BUILD_DIR:-$ROOT/build-fuzz}"
SECONDS_EACH="${FUZZ_SECONDS:-60}"
JOBS="${FUZZ_JOBS:-2}"

if ! command -v clang++ >/dev/null 2>&1 || ! command -v clang >/dev/null 2>&1; then
  echo "fuzz: clang is not installed (apt-get install clang libclang-rt-14-dev): skipped"
  exit 77
fi

set -e
SAN="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
cmake -S "$ROOT" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_C_FLAGS="$SAN" -DCMAKE_CXX_FLAGS="$SAN" \
  -DPHOTONMAP_FUZZ=ON -DPHOTONMAP_BUILD_SERVICE=OFF -DPHOTONMAP_BUILD_BENCH=OFF -DPHOTONMAP_BUILD_TESTS=ON >/dev/null
targets="fuzz_gltf_loader fuzz_seed_corpus"
[ -f "$ROOT/service/src/query_params.cpp" ] && targets="$targets fuzz_query_parser"
cmake --build "$BUILD" -j"$JOBS" --target $targets
set +e

FUZZ_DIR="$BUILD/tests/fuzz"
WORK="$BUILD/fuzz-work"
mkdir -p "$WORK/gltf" "$WORK/query" "$WORK/artifacts"
# Seeds: the repository's scenes and the builder's scenes, as glTF and GLB.
cp "$ROOT"/scenes/*/*.gltf "$WORK/gltf/"
"$FUZZ_DIR/fuzz_seed_corpus" "$WORK/gltf" || { echo "fuzz: writing the seed corpus failed"; exit 1; }
cp "$ROOT"/tests/fuzz/corpus/query/* "$WORK/query/"

# Leaks of the Embree/TBB singletons at exit are not input-dependent.
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=0:abort_on_error=1:symbolize=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"

status=0
run() {
  local name="$1" corpus="$2" dict="$3" max_len="$4"
  if [ ! -x "$FUZZ_DIR/$name" ]; then
    echo "fuzz: $name not built: skipped"
    return
  fi
  echo "fuzz: running $name for ${SECONDS_EACH}s"
  local log="$WORK/$name.log"
  local args=(-max_total_time="$SECONDS_EACH" -timeout=30 -rss_limit_mb=4096 -dict="$dict" -print_final_stats=1
              -artifact_prefix="$WORK/artifacts/$name-")
  [ "$max_len" != 0 ] && args+=(-max_len="$max_len")
  "$FUZZ_DIR/$name" "${args[@]}" "$corpus" >"$log" 2>&1
  local rc=$?
  local execs
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$')
  echo "fuzz: $name exit $rc, ${execs:-?} executions, corpus $(ls "$corpus" | wc -l) inputs"
  if [ "$rc" -ne 0 ]; then
    echo "fuzz: $name FAILED; the last lines of $log:"
    tail -n 60 "$log"
    ls -1 "$WORK/artifacts" | sed 's/^/fuzz: artifact /'
    status=1
  fi
}
# The repository scenes are ~650 KB: let the longest seed set the length limit.
run fuzz_gltf_loader "$WORK/gltf" "$ROOT/tests/fuzz/gltf.dict" 0
run fuzz_query_parser "$WORK/query" "$ROOT/tests/fuzz/query.dict" 2048
exit $status
