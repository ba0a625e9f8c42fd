#!/usr/bin/env bash
# Mesh convergence of the reference shifts: min T, its synchronisation time, the shortest
# synchronisation with the shift ending there (--end sync), and min A at the durations of the
# reference front of docs/model.md §16, for N = 25 ... 400 intervals (M chosen by atshift),
# with the observed order of convergence p = log2(|T_N − T_2N| / |T_2N − T_4N|).
# Usage: bash scripts/mesh_convergence.sh [build/apps/atshift]   (prints a Markdown table)
set -euo pipefail
cd "$(dirname "$0")/.."
atshift=${1:-build/apps/atshift}
powertrain=gearboxes/a40g-hauler.yaml
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
value() { python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(d[sys.argv[2]])" "$1" "$2"; }
declare -A T S A Y
grid=(25 50 100 200 400)
jerk_durations=(0.2315 0.232 0.233 0.234 0.236)
for N in "${grid[@]}"; do
  for shift in "1-2 6" "4-5 15"; do
    set -- $shift
    "$atshift" optimize "$powertrain" --shift "$1" --speed-kmh "$2" --intervals "$N" --no-plots --out "$out/$1-$N" >/dev/null
    T[$1,$N]=$(value "$out/$1-$N/summary.json" shift_duration_s)
    S[$1,$N]=$(value "$out/$1-$N/summary.json" sync_time_s)
    "$atshift" optimize "$powertrain" --shift "$1" --speed-kmh "$2" --intervals "$N" --end sync --no-plots \
      --out "$out/y$1-$N" >/dev/null
    Y[$1,$N]=$(value "$out/y$1-$N/summary.json" sync_time_s)
  done
  for d in "${jerk_durations[@]}"; do
    "$atshift" optimize "$powertrain" --shift 1-2 --speed-kmh 6 --objective min-jerk --duration "$d" --intervals "$N" \
      --no-plots --out "$out/j-$d-$N" >/dev/null
    A[$d,$N]=$(value "$out/j-$d-$N/summary.json" jerk_integral)
  done
done
python3 - "${grid[*]}" "${jerk_durations[*]}" <<PY
import math, sys
grid = [int(n) for n in sys.argv[1].split()]
durations = sys.argv[2].split()
T = {$(for k in "${!T[@]}"; do printf '"%s": %s, ' "$k" "${T[$k]}"; done)}
S = {$(for k in "${!S[@]}"; do printf '"%s": %s, ' "$k" "${S[$k]}"; done)}
A = {$(for k in "${!A[@]}"; do printf '"%s": %s, ' "$k" "${A[$k]}"; done)}
Y = {$(for k in "${!Y[@]}"; do printf '"%s": %s, ' "$k" "${Y[$k]}"; done)}
def order(values):
    # observed order from the last three points of the halving sequence
    a, b, c = values[-3:]
    if abs(a - b) <= 1e-9 * abs(b) or abs(b - c) <= 1e-9 * abs(c): return "independent of N"
    return "%.1f" % math.log2(abs(a - b) / abs(b - c))
rows = [("1-2 min T [s]", [T["1-2,%d" % n] for n in grid], "%.5f"),
        ("1-2 sync [s]", [S["1-2,%d" % n] for n in grid], "%.4f"),
        ("4-5 min T [s]", [T["4-5,%d" % n] for n in grid], "%.5f"),
        ("4-5 sync [s]", [S["4-5,%d" % n] for n in grid], "%.4f"),
        ("1-2 --end sync: min sync time [ms]", [1e3 * Y["1-2,%d" % n] for n in grid], "%.4f"),
        ("4-5 --end sync: min sync time [ms]", [1e3 * Y["4-5,%d" % n] for n in grid], "%.4f")]
rows += [("1-2 min A at %s s" % d, [A["%s,%d" % (d, n)] for n in grid], "%.4g") for d in durations]
print("| quantity | " + " | ".join("N = %d" % n for n in grid) + " | observed order |")
print("|---|" + "---:|" * len(grid) + "---:|")
for name, values, fmt in rows:
    print("| %s | %s | %s |" % (name, " | ".join(fmt % v for v in values), order(values)))
PY
