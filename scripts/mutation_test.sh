#!/usr/bin/env bash
# Seeded-mutation test of the test suite: applies each mutation of scripts/mutations.txt on its
# own to a scratch copy of the sources (build-mutation/), rebuilds, runs the relevant test
# binaries and prints which test killed it. Exits non-zero if any mutation survives. The
# implementation and its options: scripts/mutation_test.py (--help).
set -euo pipefail
exec python3 "$(dirname "$0")/mutation_test.py" "$@"
