#!/usr/bin/env bash
# `atshift map` under mpirun gives the table of one worker, to the byte (issue 14, item 5), and a
# run resumed under mpirun after chains were lost gives it too.
#   check.sh ATSHIFT MPIRUN POWERTRAIN
set -euo pipefail
atshift=$1 mpirun=$2 powertrain=$3
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
# CI runs as root, which Open MPI refuses unless told.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
# No InfiniBand or other fabric here: shared memory and TCP on the loopback, quietly.
export OMPI_MCA_btl=self,vader,tcp OMPI_MCA_btl_base_warn_component_unused=0
grid=(map "$powertrain" --shifts 1-2,4-5 --pedal road,0.5 --speeds 2 --objectives min-time)
"$atshift" "${grid[@]}" --jobs 1 --out "$dir/serial" > /dev/null 2> "$dir/serial.err"
"$mpirun" --oversubscribe -np 3 "$atshift" "${grid[@]}" --out "$dir/mpi" > "$dir/mpi.out" 2> "$dir/mpi.err" || {
  echo "mpirun -np 3 failed:"; cat "$dir/mpi.err"; exit 1; }
grep -q "(3 MPI ranks)" "$dir/mpi.err" || { echo "not run as 3 ranks:"; cat "$dir/mpi.err"; exit 1; }
cmp "$dir/serial/map.csv" "$dir/mpi/map.csv" || { echo "map.csv differs between --jobs 1 and mpirun -np 3"; exit 1; }
# Two chains lost, then resumed by 2 ranks.
rm "$dir/mpi/chains/chain-00000.txt" "$dir/mpi/chains/chain-00002.txt" "$dir/mpi/map.csv"
"$mpirun" --oversubscribe -np 2 "$atshift" "${grid[@]}" --resume --out "$dir/mpi" > /dev/null 2> "$dir/resume.err" || {
  echo "mpirun -np 2 --resume failed:"; cat "$dir/resume.err"; exit 1; }
grep -q "(4 already done)" "$dir/resume.err" || { echo "resume did not find 4 problems done:"; cat "$dir/resume.err"; exit 1; }
cmp "$dir/serial/map.csv" "$dir/mpi/map.csv" || { echo "map.csv differs after the resume under mpirun -np 2"; exit 1; }
# Rank 0 refusing its input after MPI has started (--resume on another grid) ends the whole job
# with exit 2 and the reason, at once: the other ranks are not left waiting for chains.
set +e
timeout 120 "$mpirun" --oversubscribe -np 2 "$atshift" map "$powertrain" --shifts 1-2,4-5 --pedal road,0.5 --speeds 3 \
  --objectives min-time --resume --out "$dir/mpi" > /dev/null 2> "$dir/refused.err"
status=$?
set -e
[ "$status" -eq 2 ] || { echo "a refused resume under mpirun exited $status (124: it hung), expected 2:"; cat "$dir/refused.err"; exit 1; }
grep -q "another grid" "$dir/refused.err" || { echo "the reason is missing:"; cat "$dir/refused.err"; exit 1; }
echo "mpirun -np 3 and a resume with -np 2: the table of one worker; a refused resume ends the job with exit 2"
