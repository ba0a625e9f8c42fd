#!/usr/bin/env bash
# The layer check of the build (cmake/CheckLayers.cmake): it passes on the library as it is, and
# it fails, naming the file and the layers, on a copy with one seeded upward include.
set -euo pipefail
source_dir=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake -DROOT="$source_dir/lib/atshift" -P "$source_dir/cmake/CheckLayers.cmake"
cp -r "$source_dir/lib/atshift" "$work/atshift"
echo '#include "atshift/gearbox/reduced_gearbox.hpp"' >> "$work/atshift/ocp/nlp.hpp"
if cmake -DROOT="$work/atshift" -P "$source_dir/cmake/CheckLayers.cmake" > "$work/out.txt" 2>&1; then
  echo "the seeded violation passed the layer check" >&2
  exit 1
fi
grep -q "lib/atshift/ocp/nlp.hpp: the ocp layer includes gearbox" "$work/out.txt" || { cat "$work/out.txt" >&2; exit 1; }
echo "layer check: clean tree passes, seeded violation rejected"
