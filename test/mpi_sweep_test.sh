#!/usr/bin/env bash
# `mpirun -np 2 hytrack sweep …` and `hytrack sweep -j 2 …` write the same sweep.csv.
set -euo pipefail
hytrack=$1
mpiexec=$2
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
args=(sweep --x1 0:4:5 --x2 -2:10:4 --set gains.kd=0.4:0.6:2 --no-plots)
"$hytrack" "${args[@]}" -j 2 --out "$dir/threads" > "$dir/threads.log"
"$mpiexec" -np 2 --oversubscribe --allow-run-as-root "$hytrack" "${args[@]}" --out "$dir/mpi" > "$dir/mpi.log"
grep -q "2 process(es)" "$dir/mpi.log" || { echo "the MPI run did not use 2 ranks:"; cat "$dir/mpi.log"; exit 1; }
rows=$(($(wc -l < "$dir/mpi/sweep.csv") - 1))
[ "$rows" -eq $((5 * 4 * 2 * 3)) ] || { echo "expected 120 rows, got $rows"; exit 1; }
cmp "$dir/threads/sweep.csv" "$dir/mpi/sweep.csv"
diff <(sort "$dir/threads/sweep.csv") <(sort "$dir/mpi/sweep.csv")
echo "MPI (2 ranks) and threaded sweeps agree on $rows rows"
