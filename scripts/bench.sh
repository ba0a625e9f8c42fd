#!/usr/bin/env bash
# Builds atshift (Release), runs every benchmark binary with JSON output into
# <build>/bench/, and renders benchmarks/RESULTS.md from it (scripts/render_bench.py).
#
#   bash scripts/bench.sh                     # build/ , 3 repetitions (medians reported)
#   BENCH_REPETITIONS=1 bash scripts/bench.sh # quicker, noisier
#   ATSHIFT_BUILD_DIR=build-bench bash scripts/bench.sh
#   BENCH_CONCERNS=nlp bash scripts/bench.sh   # only the NLP part: the KKT and dynamics
#                                              # sections of RESULTS.md are kept as they are
#
# The KKT benchmark takes about 6 minutes per repetition on 2 cores (the dense
# factorisation of the 2000-set chain alone takes seconds); run it on a quiet machine.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
build=${ATSHIFT_BUILD_DIR:-build}
repetitions=${BENCH_REPETITIONS:-3}
jobs=$(nproc)

cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DATSHIFT_BUILD_BENCHMARKS=ON >/dev/null
cmake --build "$build" -j"$jobs"

out="$build/bench"
mkdir -p "$out"
shopt -s nullglob
binaries=("$build"/benchmarks/atshift_bench_*)
[ ${#binaries[@]} -gt 0 ] || { echo "bench.sh: no benchmark binaries in $build/benchmarks" >&2; exit 1; }
concerns=${BENCH_CONCERNS:-}
for binary in "${binaries[@]}"; do
  [ -x "$binary" ] || continue
  concern=${binary##*/atshift_bench_}
  if [ -n "$concerns" ] && [[ " $concerns " != *" $concern "* ]]; then continue; fi
  echo "== $concern"
  extra=()
  [ "$repetitions" -gt 1 ] && extra=(--benchmark_repetitions="$repetitions")
  "$binary" --benchmark_format=json "${extra[@]}" > "$out/$concern.json"
done

cpu=$(lscpu | sed -n 's/^Model name:[[:space:]]*//p' | head -n1)
cores=$(nproc)
if [ -z "$concerns" ] || [[ " $concerns " == *" kkt "* ]]; then
  python3 scripts/render_bench.py "$out/kkt.json" "$out/dynamics.json" benchmarks/RESULTS.md \
    --cpu "${cpu:-unknown}" --cores "$cores" --date "$(date -u '+%Y-%m-%d %H:%M UTC')" \
    --repetitions "$repetitions" --compiler "$(c++ --version | head -n1)"
fi  # otherwise the KKT and dynamics sections stay; render_bench_nlp.py replaces its own
# The whole process of the 1-2 min-T problem (load, build, solve, write), five times.
: > "$out/process_seconds.txt"
for run in 1 2 3 4 5; do
  start=$(date +%s.%N)
  "$build"/apps/atshift optimize gearboxes/a40g-hauler.yaml --shift 1-2 --speed-kmh 6 --no-plots --out "$out/process-run" >/dev/null
  end=$(date +%s.%N)
  python3 -c "print($end - $start)" >> "$out/process_seconds.txt"
done
python3 scripts/render_bench_nlp.py "$out/nlp.json" "$out/process_seconds.txt" benchmarks/RESULTS.md
echo "bench.sh: wrote benchmarks/RESULTS.md (JSON in $out/)"
