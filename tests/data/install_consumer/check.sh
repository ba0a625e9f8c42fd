#!/usr/bin/env bash
# Installs the atshift build in $1 into a temporary prefix, configures and builds this small
# consumer project with find_package(atshift), and runs it on the reference gearbox: the
# library is installable and usable as the README says (tests/CMakeLists.txt registers it).
set -euo pipefail
build=$1
source_dir=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" >/dev/null
# The public headers are installed, the internal ones (which include Ipopt) are not.
[[ -f "$work/prefix/include/atshift/ocp/ipopt_solver.hpp" ]]
if find "$work/prefix/include" -name '*_internal.hpp' | grep -q .; then
  echo "an internal header was installed" >&2
  exit 1
fi
cmake -S "$(dirname "$0")" -B "$work/consumer" -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
cmake --build "$work/consumer" >/dev/null
output=$("$work/consumer/consumer" "$source_dir/gearboxes/nezhadali2015-9speed.yaml")
echo "$output"
[[ "$output" == *"gear 1 ratio 3.8667"* ]]
