#!/usr/bin/env bash
# Build the fuzz targets (clang's libFuzzer, with ASan and UBSan) in build-fuzz/ (or FUZZ_BUILD) and run each
# for SECONDS over its corpus. A crash, a leak, a hang (-timeout), an allocation over
# -malloc_limit_mb or a process over -rss_limit_mb stops that target, leaves the input in
# <build folder>/crashes/<target>/ and makes the script fail. Details: docs/robustness.md.
# Usage: fuzz/run.sh [SECONDS] [TARGET ...]        (default 10 s each; targets: stl checkpoint options runfile)
#   FUZZ_JOBS=N  build with N jobs (default 2)     FUZZ_ARGS="..."  more libFuzzer flags
set -euo pipefail
cd "$(dirname "$0")/.."
secs=${1:-10}
[ $# -gt 0 ] && shift
targets=${*:-stl checkpoint options runfile}
# FUZZ_BUILD=DIR: a build folder configured with -DSCREE_FUZZ=ON already (tools/sanitize.sh's
# build-asan with clang) is used as it is; the default build-fuzz/ is configured here
b=${FUZZ_BUILD:-build-fuzz}
if ! grep -q "^SCREE_FUZZ:BOOL=ON" "$b/CMakeCache.txt" 2> /dev/null; then
  mkdir -p "$b"
  cmake -S . -B "$b" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSCREE_FUZZ=ON -DBUILD_TESTING=OFF \
    -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ > "$b"/config.log 2>&1 || { cat "$b"/config.log; exit 1; }
fi
cmake --build "$b" -j"${FUZZ_JOBS:-2}" --target $(printf 'fuzz_%s ' $targets)
# leaks inside the system's HDF5 library on a damaged file are not Scree's (tools/lsan.supp)
export ASAN_OPTIONS="${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1:allocator_may_return_null=0}"
export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$PWD/tools/lsan.supp:print_suppressions=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
status=0
for t in $targets; do
  work="$b"/corpus/$t crashes="$b"/crashes/$t
  mkdir -p "$work" "$crashes"
  # new inputs go to the first folder; the committed seeds and the regression inputs are read only
  seeds=(fuzz/corpus/"$t")
  [ -d tests/data/fuzz/"$t" ] && seeds+=(tests/data/fuzz/"$t")
  echo "fuzz: $t for ${secs} s"
  if ! "$b"/fuzz/fuzz_"$t" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=1024 \
      -max_len=65536 -print_final_stats=1 -artifact_prefix="$crashes"/ ${FUZZ_ARGS:-} "$work" "${seeds[@]}" 2> "$b"/"$t".log; then
    status=1
    echo "fuzz: $t FAILED (input in $crashes/):"
    grep -E "ERROR|SUMMARY|Test unit written|==[0-9]+==" "$b"/"$t".log | head -20 || true
  fi
  echo "fuzz: $t: $(grep -E "^stat::number_of_executed_units|^stat::average_exec_per_sec|^stat::peak_rss_mb|#[0-9]+[[:space:]]+DONE" "$b"/"$t".log | tr '\n' ' ' || true)"
done
exit $status
