#!/usr/bin/env bash
# Installs what is missing, builds atshift (Release, and ASan+UBSan with the debug checks on:
# ATSHIFT_DEBUG_CHECKS, assert and Eigen's size and index checks), and runs the test suite in
# both builds, then runs the fuzz targets (scripts/fuzz.sh, FUZZ_SECONDS each, default 60).
# All three builds treat warnings as errors (ATSHIFT_WERROR; FUZZ_WERROR for scripts/fuzz.sh).
# This is the README's test command and what .ci/run calls.
# BUILD_DIR, SANITIZE_BUILD_DIR and FUZZ_BUILD_DIR override build/, build-sanitize/ and
# build-fuzz/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
jobs=$(nproc)
build=${BUILD_DIR:-build}
build_sanitize=${SANITIZE_BUILD_DIR:-build-sanitize}
started=$SECONDS

echo "== Release build and tests"
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DATSHIFT_WERROR=ON >/dev/null
cmake --build "$build" -j"$jobs"
ctest --test-dir "$build" --output-on-failure -j"$jobs"
echo "   ($((SECONDS - started)) s so far)"

echo "== AddressSanitizer + UndefinedBehaviorSanitizer build with debug checks, and tests"
# ctest starts the tests it knows to be longest first, from the costs it recorded; a fresh
# sanitizer build has none, so it takes the Release run's (a solve is about seven times slower
# under the sanitizers, uniformly enough to keep the order). Without them a four-minute test
# could start last and run alone.
mkdir -p "$build_sanitize/Testing/Temporary"
cp "$build/Testing/Temporary/CTestCostData.txt" "$build_sanitize/Testing/Temporary/CTestCostData.txt" 2>/dev/null || true
cmake -S . -B "$build_sanitize" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DATSHIFT_SANITIZE=ON -DATSHIFT_BUILD_BENCHMARKS=OFF \
  -DATSHIFT_DEBUG_CHECKS=ON -DATSHIFT_WERROR=ON >/dev/null
cmake --build "$build_sanitize" -j"$jobs"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir "$build_sanitize" --output-on-failure -j"$jobs"
echo "   ($((SECONDS - started)) s so far)"

echo "== libFuzzer targets: ${FUZZ_SECONDS:-60} s each (FUZZ_SECONDS)"
# The three targets side by side on however many cores: a minute of wall time, not two on 2 cores.
FUZZ_PARALLEL=${FUZZ_PARALLEL:-3} FUZZ_WERROR=ON bash scripts/fuzz.sh
echo "== all tests passed in $((SECONDS - started)) s"
