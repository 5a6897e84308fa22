#!/usr/bin/env bash
# Build Scree (engine, binary and tests) with AddressSanitizer and UndefinedBehaviorSanitizer in
# build-asan/ and run the test suite under them; any report fails the test that caused it.
# With clang installed (tools/setup.sh --fuzz) the build is clang's and also holds the libFuzzer
# targets, so `FUZZ_BUILD=build-asan fuzz/run.sh` runs them without a build of their own;
# otherwise it is gcc's. Optimised at -O1 with line tables only (-g1): enough for the reports'
# stack traces.
# Usage: tools/sanitize.sh [ctest options]     (run tools/setup.sh first; details: docs/robustness.md)
#   SANITIZE_LABELS=REGEX  the ctest labels to run (default below)   JOBS=N  build jobs (default 2)
set -euo pipefail
cd "$(dirname "$0")/.."
mkdir -p build-asan
compilers=()
fuzz=OFF
if command -v clang++ > /dev/null && [ -e "$(clang++ -print-file-name=libclang_rt.fuzzer-x86_64.a)" ]; then
  compilers=(-DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++)
  fuzz=ON
fi
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -DNDEBUG" \
  "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -DNDEBUG" -DSCREE_SANITIZE=ON -DSCREE_FUZZ=$fuzz -DSCREE_WERROR=ON "${compilers[@]}" \
  > build-asan/config.log 2>&1 || { cat build-asan/config.log; exit 1; }
cmake --build build-asan -j"${JOBS:-2}"
# leaks are reported at exit; tools/lsan.supp silences third-party libraries only
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1}"
export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$PWD/tools/lsan.supp:print_suppressions=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
# Every label but the long runs: dragline (about 160 s plain, far longer instrumented), scenario,
# tutorial and lab (whole scenario scripts, run plain by the README's command), study (GNU
# parallel over scenario runs) and repl (a terminal session driven by timing). They run plain in
# the main suite. .ci/run trims this further (see there).
labels=${SANITIZE_LABELS:-'^(core|physics|io|lua|robustness|bodies|geometry|bonds|determinism|render|rig|sandbox|extremes)$'}
ctest --test-dir build-asan --output-on-failure -L "$labels" "$@"
