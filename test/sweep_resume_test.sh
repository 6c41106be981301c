#!/usr/bin/env bash
# The fault injection: a sweep killed (SIGKILL, SIGTERM) at seeded random moments and
# resumed ends byte-identical to the uninterrupted sweep, every time; parts merged equal the
# undivided sweep; a merge with a part missing or from another sweep, and a resume of a changed
# sweep, are refused. With a second argument (mpiexec), instead: SIGTERM under mpirun -np 2.
set -euo pipefail
hytrack=$1
mpiexec=${2:-}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

args=(sweep --x1 0:5:16 --x2 -5:15:16 -j 2 --no-plots --progress-interval 1000)
start=$(date +%s%N)
"$hytrack" "${args[@]}" --out "$dir/ref" > /dev/null 2>&1 || fail "the uninterrupted sweep"
duration_ms=$(( ($(date +%s%N) - start) / 1000000 ))  # about 400 ms on two cores; longer under sanitizers
same_as_ref() {  # $1: a finished sweep's directory
  for f in sweep.csv roa_pd.dat roa_ideal.dat roa_dissipative.dat roa_pd.gp; do
    cmp -s "$dir/ref/$f" "$1/$f" || fail "$1/$f differs from the uninterrupted sweep's"
  done
  [ ! -e "$1.journal" ] || fail "$1.journal is left after the sweep finished"
}

# A seeded moment in [10 %, 85 %) of the uninterrupted sweep's duration.
RANDOM=24
moment() {
  local ms=$(( duration_ms / 10 + RANDOM % (duration_ms * 3 / 4 + 1) ))
  printf '%d.%03d' $((ms / 1000)) $((ms % 1000))
}

if [ -z "$mpiexec" ]; then
# 1. SIGKILL at 20 moments; every other trial kills the resumed run once more.
cut=0
for trial in $(seq 1 20); do
  out="$dir/kill$trial"
  "$hytrack" "${args[@]}" --out "$out" > /dev/null 2>&1 & pid=$!
  sleep "$(moment)"; kill -9 "$pid" 2> /dev/null || true; wait "$pid" 2> /dev/null || true
  [ -e "$out.journal" ] && cut=$((cut + 1))
  if [ $((trial % 2)) -eq 0 ]; then
    "$hytrack" "${args[@]}" --out "$out" --resume > /dev/null 2>&1 & pid=$!
    sleep "$(moment)"; kill -9 "$pid" 2> /dev/null || true; wait "$pid" 2> /dev/null || true
  fi
  "$hytrack" "${args[@]}" --out "$out" --resume > "$dir/log" 2>&1 || { cat "$dir/log"; fail "resume after kill $trial"; }
  same_as_ref "$out"
done
[ "$cut" -ge 1 ] || fail "none of 20 kills landed in the middle of the sweep"  # timing: fewer under load (ctest -j2, ASan)
echo "SIGKILL at 20 moments ($cut in the middle of the sweep): every resumed sweep equals the uninterrupted one"

# 2. SIGTERM: the rows so far in sweep.csv, exit 143, then --resume.
terminated=0
for trial in 1 2 3; do
  out="$dir/term$trial"
  code=0
  "$hytrack" "${args[@]}" --out "$out" > "$dir/log" 2>&1 & pid=$!
  sleep "$(moment)"; kill -TERM "$pid" 2> /dev/null || true; wait "$pid" || code=$?
  [ "$code" -eq 0 ] || [ "$code" -eq 143 ] || { cat "$dir/log"; fail "SIGTERM gave exit $code"; }
  [ "$code" -eq 143 ] && terminated=$((terminated + 1))
  if [ "$code" -eq 143 ] && ! grep -q "before the sweep started; nothing was written" "$dir/log"; then
    grep -q -- "--resume" "$dir/log" || { cat "$dir/log"; fail "the SIGTERM message does not name --resume"; }
    [ -s "$out/sweep.csv" ] || fail "no sweep.csv after SIGTERM"
  fi
  "$hytrack" "${args[@]}" --out "$out" --resume > /dev/null 2>&1 || fail "resume after SIGTERM $trial"
  same_as_ref "$out"
done
echo "SIGTERM at 3 moments ($terminated stopped it, exit 143): the resumed sweep equals the uninterrupted one"

# 3. Parts, merged in any order, equal the undivided sweep; incomplete sets are refused.
for k in 1 2 3; do "$hytrack" "${args[@]}" --part "$k/3" --out "$dir/part$k" > /dev/null 2>&1 || fail "part $k/3"; done
"$hytrack" sweep-merge "$dir/part2" "$dir/part3" "$dir/part1" --no-plots --out "$dir/merged" > /dev/null || fail "merge"
same_as_ref "$dir/merged"
code=0; "$hytrack" sweep-merge "$dir/part1" "$dir/part3" --out "$dir/x" > "$dir/log" 2>&1 || code=$?
[ "$code" -eq 2 ] && grep -q "2/3 missing" "$dir/log" || { cat "$dir/log"; fail "a merge without part 2/3 was not refused"; }
"$hytrack" sweep --x1 0:5:16 --x2 -5:15:17 -j 2 --no-plots --part 2/3 --out "$dir/other2" > /dev/null 2>&1
code=0; "$hytrack" sweep-merge "$dir/part1" "$dir/other2" "$dir/part3" --out "$dir/x" > "$dir/log" 2>&1 || code=$?
[ "$code" -eq 2 ] && grep -q "is a part of another sweep.*axis 2: v1_0=-5:15:16, now v1_0=-5:15:17" "$dir/log" ||
  { cat "$dir/log"; fail "a part of another sweep was merged"; }
[ ! -e "$dir/x" ] || fail "a refused merge wrote its output"
echo "parts 1/3, 2/3, 3/3 merged equal the undivided sweep; a missing part and a part of another sweep are refused"

# 4. A resumed sweep whose scenario changed is refused, naming the key.
printf 't_end: 30\ngains:\n  kd: 0.5\n' > "$dir/s.yaml"
"$hytrack" sweep --scenario "$dir/s.yaml" --x1 0:5:16 --x2 -5:15:16 -j 2 --no-plots --out "$dir/changed" > /dev/null 2>&1 & pid=$!
sleep "$(moment)"; kill -9 "$pid" 2> /dev/null || true; wait "$pid" 2> /dev/null || true
if [ -e "$dir/changed.journal" ]; then
  printf 't_end: 30\ngains:\n  kd: 0.6\n' > "$dir/s.yaml"
  code=0; "$hytrack" sweep --scenario "$dir/s.yaml" --x1 0:5:16 --x2 -5:15:16 -j 2 --no-plots --out "$dir/changed" --resume > "$dir/log" 2>&1 || code=$?
  [ "$code" -eq 2 ] && grep -q "scenario key gains.kd: 0.5, now 0.6" "$dir/log" || { cat "$dir/log"; fail "a changed scenario was resumed"; }
  echo "resuming a sweep whose scenario changed is refused: $(grep -o 'scenario key[^(]*' "$dir/log")"
fi

fi

# 5. MPI: SIGTERM to the ranks (as a batch scheduler sends it) at 3 moments, then --resume.
if [ -n "$mpiexec" ]; then
  mpi=("$mpiexec" -np 2 --oversubscribe --allow-run-as-root)
  margs=(sweep --x1 0:5:16 --x2 -5:15:16 --no-plots --progress-interval 1000)
  stopped=0
  for trial in 1 2 3; do
    out="$dir/mpi$trial"
    code=0
    "${mpi[@]}" "$hytrack" "${margs[@]}" --out "$out" > "$dir/log" 2>&1 & pid=$!
    # Once the journal exists every rank handles the signal (its guard is installed before
    # MPI_Init); a signal before a rank's main() would kill it, as it kills any program.
    for _ in $(seq 1 2000); do [ -e "$out.journal" ] || ! kill -0 "$pid" 2> /dev/null && break; sleep 0.01; done
    sleep "0.0$((2 * trial + 1))"
    pkill -TERM -P "$pid" -x hytrack 2> /dev/null || true
    # Further SIGTERMs, as mpirun sends them to abort the ranks still running, are only recorded:
    # in trial 2 they come every millisecond until the job ends.
    if [ "$trial" -eq 2 ]; then
      while kill -0 "$pid" 2> /dev/null; do pkill -TERM -P "$pid" -x hytrack 2> /dev/null || true; sleep 0.001; done
    fi
    wait "$pid" || code=$?
    if [ "$code" -ne 0 ]; then
      stopped=$((stopped + 1))
      [ "$code" -eq 143 ] || { cat "$dir/log"; fail "mpirun exited $code after SIGTERM to the ranks"; }
      # No rank dies of a signal (mpirun aborts the others once one exits non-zero).
      ! grep -q "exited on signal" "$dir/log" || { cat "$dir/log"; fail "a rank was killed by a signal"; }
      # (a signal before the sweep started its journal leaves nothing to write)
      [ ! -e "$out.journal" ] || grep -q "interrupted by SIGTERM" "$dir/log" || { cat "$dir/log"; fail "rank 0 did not write the rows so far"; }
    fi
    "${mpi[@]}" "$hytrack" "${margs[@]}" --out "$out" --resume > "$dir/log" 2>&1 || { cat "$dir/log"; fail "MPI resume $trial"; }
    same_as_ref "$out"
  done
  [ "$stopped" -ge 2 ] || fail "only $stopped of 3 SIGTERMs stopped the MPI sweep"
  echo "SIGTERM to 2 MPI ranks at 3 moments, once repeated until it ended ($stopped stopped it): exit 143, every rank's rows kept, the resumed sweep equals the threaded one"
fi
