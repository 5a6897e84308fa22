#!/usr/bin/env bash
# Build Scree (engine, binary and tests) with AddressSanitizer and UndefinedBehaviorSanitizer in
# build-asan/ and run the test suite under them; any report fails the test that caused it.
# Usage: tools/sanitize.sh [ctest options]     (run tools/setup.sh first; details: docs/robustness.md)
#   SANITIZE_LABELS=REGEX  the ctest labels to run (default below)   JOBS=N  build jobs (default 2)
set -euo pipefail
cd "$(dirname "$0")/.."
mkdir -p build-asan
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSCREE_SANITIZE=ON -DSCREE_WERROR=ON > build-asan/config.log 2>&1 ||
  { cat build-asan/config.log; exit 1; }
cmake --build build-asan -j"${JOBS:-2}"
# leaks are reported at exit; tools/lsan.supp silences third-party libraries only
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1}"
export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$PWD/tools/lsan.supp:print_suppressions=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
# Every label but the long runs: dragline (about 160 s plain, far longer instrumented), scenario
# and tutorial (whole scenario scripts, run plain by the README's command), and repl (a terminal
# session driven by timing). They run plain in the main suite.
labels=${SANITIZE_LABELS:-'^(core|physics|io|lua|robustness|bodies|geometry|bonds|determinism|render|rig)$'}
ctest --test-dir build-asan --output-on-failure -L "$labels" "$@"
