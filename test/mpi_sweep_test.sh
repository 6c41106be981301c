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
grep -q "2 processes" "$dir/mpi.log" || { echo "the MPI run did not use 2 ranks:"; cat "$dir/mpi.log"; exit 1; }
rows=$(($(wc -l < "$dir/mpi/sweep.csv") - 1))
[ "$rows" -eq $((5 * 4 * 2 * 3)) ] || { echo "expected 120 rows, got $rows"; exit 1; }
cmp "$dir/threads/sweep.csv" "$dir/mpi/sweep.csv"
diff <(sort "$dir/threads/sweep.csv") <(sort "$dir/mpi/sweep.csv")
echo "MPI (2 ranks) and threaded sweeps agree on $rows rows"

# Measurement noise: every point has its own stream derived from the seed, so -j 1, -j 2 and
# 2 MPI ranks write the same rows.
noisy=(sweep --x1 1:3:3 --x2 0:8:3 --set implementation.sample_period=0.02:0.02:1
       --set implementation.noise_std=0.01:0.01:1 --set implementation.seed=7:7:1
       --controllers dissipative,ideal --set t_end=9:9:1 --no-plots)
"$hytrack" "${noisy[@]}" -j 1 --out "$dir/noisy1" > /dev/null
"$hytrack" "${noisy[@]}" -j 2 --out "$dir/noisy2" > /dev/null
"$mpiexec" -np 2 --oversubscribe --allow-run-as-root "$hytrack" "${noisy[@]}" --out "$dir/noisympi" > /dev/null
cmp "$dir/noisy1/sweep.csv" "$dir/noisy2/sweep.csv"
cmp "$dir/noisy1/sweep.csv" "$dir/noisympi/sweep.csv"
echo "noisy sweeps agree across -j 1, -j 2 and 2 MPI ranks"

# An n-DOF sweep (the arm over two initial joint angles, sampled with noise): the same rows and
# heat-map data from -j 1, -j 2 and 2 MPI ranks.
arm=(sweep --scenario "$(dirname "$0")/../examples/scenarios/arm-floor.yaml" --set x0.q.0=0.5:0.7:4
     --set x0.q.1=-1.3:-1.1:3 --set implementation.sample_period=0.005:0.005:1
     --set implementation.noise_std=0.0005:0.0005:1 --set t_end=1.2:1.2:1 --no-plots)
"$hytrack" "${arm[@]}" -j 1 --out "$dir/arm1" > /dev/null
"$hytrack" "${arm[@]}" -j 2 --out "$dir/arm2" > /dev/null
"$mpiexec" -np 2 --oversubscribe --allow-run-as-root "$hytrack" "${arm[@]}" --out "$dir/armmpi" > "$dir/armmpi.log"
grep -q "2 processes" "$dir/armmpi.log" || { echo "the n-DOF MPI run did not use 2 ranks:"; cat "$dir/armmpi.log"; exit 1; }
cmp "$dir/arm1/sweep.csv" "$dir/arm2/sweep.csv"
cmp "$dir/arm1/sweep.csv" "$dir/armmpi/sweep.csv"
cmp "$dir/arm1/roa_pd.dat" "$dir/armmpi/roa_pd.dat"
echo "n-DOF sweeps agree across -j 1, -j 2 and 2 MPI ranks ($(($(wc -l < "$dir/arm1/sweep.csv") - 1)) rows)"
