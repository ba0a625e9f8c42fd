#!/usr/bin/env bash
# Installs what is missing, builds atshift, and runs the main job on the built-in reference
# powertrain (gearboxes/a40g-hauler.yaml with gearboxes/nezhadali2015-9speed.yaml), writing
# everything under results/.
# It builds only what the main job runs: the command-line program (CMake target atshift_cli,
# build/apps/atshift) and the library it links, not the tests or the benchmarks, which
# scripts/test.sh and scripts/bench.sh build in the same build/ (the configuration is the same).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target atshift_cli
mkdir -p results
build/apps/atshift check gearboxes/nezhadali2015-9speed.yaml
build/apps/atshift ratios gearboxes/nezhadali2015-9speed.yaml | tee results/ratios.txt
build/apps/atshift ratios gearboxes/nezhadali2015-9speed.yaml --json > results/ratios.json
for gear_speed in "1 6" "2 6" "4 15" "5 15"; do
  set -- $gear_speed
  build/apps/atshift operating-point gearboxes/a40g-hauler.yaml --gear "$1" --speed-kmh "$2" --json > "results/operating-point-$1-$2kmh.json"
done
build/apps/atshift simulate gearboxes/a40g-hauler.yaml --shift 1-2 --speed-kmh 6 --fuel cut --out results/simulate-1-2
build/apps/atshift simulate gearboxes/a40g-hauler.yaml --shift 4-5 --speed-kmh 15 --fuel cut --out results/simulate-4-5
# The paper's study: for each scenario of the powertrain file (1-2 at 6 km/h, 4-5 at 15 km/h),
# min T, the end of the front (zero jerk) and a front of 8 points, with plots, and the table
# of §4.1-4.2.
build/apps/atshift optimize gearboxes/a40g-hauler.yaml --objective min-time --out results/min-time
build/apps/atshift optimize gearboxes/a40g-hauler.yaml --objective zero-jerk --out results/zero-jerk
build/apps/atshift pareto gearboxes/a40g-hauler.yaml --points 8 --out results/pareto | tee results/pareto.txt
echo "results written to results/"
