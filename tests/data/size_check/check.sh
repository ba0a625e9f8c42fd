#!/usr/bin/env bash
# scripts/check_sizes.py finds both excesses in a made-up library: a file of 601 lines and a
# function of 121, and passes once they are within bounds (lambdas and comments inside a
# function count with it; braces in strings and comments do not).
set -euo pipefail
python=$1 root=$2
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
mkdir -p "$dir/lib/layer"
{
  echo 'int shortOne() {'
  echo '  return 1;  // "}" in a comment'
  echo '}'
  echo 'int longOne(int a,'
  echo '            int b) {'
  for i in $(seq 1 118); do echo "  a += b * $i;  // \"{\""; done
  echo '}'
} > "$dir/lib/layer/long_function.cpp"
for i in $(seq 1 601); do echo "// line $i"; done > "$dir/lib/layer/long_file.hpp"
if out=$("$python" "$root/scripts/check_sizes.py" "$dir/lib"); then
  echo "check_sizes.py passed a library with excesses"; exit 1
fi
grep -q "long_function.cpp:4: a function of 121 lines" <<<"$out" || { echo "the 121-line function not found: $out"; exit 1; }
grep -q "long_file.hpp: 601 lines" <<<"$out" || { echo "the 601-line file not found: $out"; exit 1; }
[ "$(grep -c . <<<"$out")" -eq 2 ] || { echo "more than the two excesses: $out"; exit 1; }
# Within bounds: a 120-line function and a 600-line file pass.
sed -i '6d' "$dir/lib/layer/long_function.cpp"
sed -i '1d' "$dir/lib/layer/long_file.hpp"
"$python" "$root/scripts/check_sizes.py" "$dir/lib" || { echo "check_sizes.py refused a library within bounds"; exit 1; }
echo "ok"
