#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz (clang, ASan+UBSan, option ATSHIFT_FUZZ) in
# build-fuzz/ and runs each for FUZZ_SECONDS seconds (default 60) from its seed corpus.
# Fails on any finding: a crash, a sanitizer report, a non-InputError exception (the targets
# abort on it), a timeout (-timeout, one input) or running out of memory. A finding is saved
# as build-fuzz/findings/<target>/crash-* (or timeout-*, oom-*): reproduce it with
#   build-fuzz/tests/fuzz/<target> build-fuzz/findings/<target>/crash-...
# then add it to tests/data/fuzz_regressions/ (see the README there).
#
# Environment: FUZZ_SECONDS (per target, default 60), FUZZ_TARGETS (default all three),
# FUZZ_BUILD_DIR (default build-fuzz), FUZZ_JOBS (build parallelism, default nproc),
# FUZZ_PARALLEL (targets run at once, default nproc), FUZZ_WERROR (ON: warnings are errors, as
# scripts/test.sh builds; default OFF).
# The working corpora in build-fuzz/corpus/<target>/ grow from run to run.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${FUZZ_SECONDS:-60}
targets=${FUZZ_TARGETS:-"fuzz_gearbox_loader fuzz_powertrain_loader fuzz_cli"}
build=${FUZZ_BUILD_DIR:-build-fuzz}
jobs=${FUZZ_JOBS:-$(nproc)}

echo "== libFuzzer targets (clang, ASan+UBSan) in $build"
cmake -S . -B "$build" -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Debug \
  -DATSHIFT_FUZZ=ON -DATSHIFT_BUILD_TESTS=OFF -DATSHIFT_BUILD_BENCHMARKS=OFF -DATSHIFT_WERROR="${FUZZ_WERROR:-OFF}" >/dev/null
# shellcheck disable=SC2086
cmake --build "$build" -j"$jobs" --target $targets
build=$(cd "$build" && pwd)  # absolute: fuzz_cli runs in a sandbox directory of its own
root=$(pwd)

# Seed corpora: the gearbox and powertrain files of the repository, the malformed test files,
# the fuzz regressions, and a handful of command lines. Powertrain seeds name their gearbox by
# its bare file name (the powertrain target resolves it in gearboxes/ and skips other paths).
seed() {  # seed TARGET FILE...
  local dir="$build/corpus/$1"
  shift
  mkdir -p "$dir"
  for file in "$@"; do [ -f "$file" ] && cp "$file" "$dir/seed-$(basename "$(dirname "$file")")-$(basename "$file")"; done
  return 0
}
seed_powertrain() {
  local dir="$build/corpus/fuzz_powertrain_loader"
  mkdir -p "$dir"
  for file in "$@"; do
    [ -f "$file" ] || continue
    sed 's|\.\./\.\./\.\./gearboxes/||' "$file" > "$dir/seed-$(basename "$(dirname "$file")")-$(basename "$file")"
  done
}
shopt -s nullglob
seed fuzz_gearbox_loader gearboxes/*.yaml tests/data/malformed/*.yaml tests/data/fuzz_regressions/gearbox/*
seed_powertrain gearboxes/a40g-hauler.yaml tests/data/malformed_powertrain/*.yaml tests/data/powertrain/*.yaml \
  tests/data/fuzz_regressions/powertrain/*
seed fuzz_cli tests/fuzz/corpus/cli/* tests/data/fuzz_regressions/cli/*

declare -A dict=([fuzz_gearbox_loader]=gearbox [fuzz_powertrain_loader]=powertrain [fuzz_cli]=cli)
declare -A max_len=([fuzz_gearbox_loader]=8192 [fuzz_powertrain_loader]=8192 [fuzz_cli]=1024)
# The targets run side by side, up to FUZZ_PARALLEL at a time (default nproc): each is one
# process, so on two cores two of them take the time of one.
fuzz_one() {  # fuzz_one TARGET: runs it and writes its exit status to $build/fuzz-TARGET.status
  local target=$1 status=0
  local findings="$build/findings/$target" log="$build/fuzz-$target.log"
  mkdir -p "$findings"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "$build/tests/fuzz/$target" -max_total_time="$seconds" -timeout=60 -rss_limit_mb=2048 \
      -max_len="${max_len[$target]}" -dict="$root/tests/fuzz/${dict[$target]}.dict" -print_final_stats=1 \
      -artifact_prefix="$findings/" "$build/corpus/$target" >"$log" 2>&1 || status=$?
  echo "$status" > "$build/fuzz-$target.status"
}
parallel=${FUZZ_PARALLEL:-$(nproc)}
running=0
for target in $targets; do
  echo "== $target: ${seconds} s"
  rm -f "$build/fuzz-$target.status"
  fuzz_one "$target" &
  running=$((running + 1))
  if [ "$running" -ge "$parallel" ]; then
    wait -n || true
    running=$((running - 1))
  fi
done
wait || true
failed=()
summary=()
for target in $targets; do
  findings="$build/findings/$target"
  log="$build/fuzz-$target.log"
  status=$(cat "$build/fuzz-$target.status" 2>/dev/null || echo "no status")
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  speed=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 || true)
  corpus_size=$(find "$build/corpus/$target" -type f | wc -l)
  summary+=("$target: ${execs:-?} executions (${speed:-?}/s), ${cov:-cov: ?}, corpus $corpus_size, exit $status")
  if [ "$status" != 0 ]; then
    failed+=("$target")
    echo "!! $target found something (exit $status); the end of $log:"
    tail -40 "$log"
    ls -l "$findings"
  fi
done
echo "== fuzzing summary"
printf '  %s\n' "${summary[@]}"
if [ ${#failed[@]} -ne 0 ]; then
  echo "fuzz: findings in ${failed[*]} (inputs under $build/findings/)"
  exit 1
fi
echo "fuzz: no findings"
