#!/usr/bin/env bash
# Records the 1-DOF outputs that test/golden_test.cc compares every later build with
# (on the paper's example every status, count, mode and event stays as it is and every
# number within 1e-9 relative, whatever is generalised). Run it only to re-record on purpose,
# with the build whose outputs are the reference:  scripts/record-golden.sh [HYTRACK] [DIR]
# Each case is one line of test/golden/cases.txt: a name and the arguments after `hytrack`.
set -euo pipefail
cd "$(dirname "$(readlink -f "$0")")/.."
hytrack=${1:-build/apps/hytrack}
dir=${2:-test/golden}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
while read -r name args; do
  case "$name" in ''|'#'*) continue ;; esac
  # shellcheck disable=SC2086  # the arguments are split as written in cases.txt
  "$hytrack" $args --out "$tmp/$name" > /dev/null
  rm -rf "${dir:?}/$name"
  mkdir -p "$dir/$name"
  # The data files only: figure scripts name paths, summary stats carry wall-clock times.
  for f in "$tmp/$name"/*.csv "$tmp/$name"/summary.json; do
    [ -e "$f" ] && cp "$f" "$dir/$name/"
  done
  echo "recorded $dir/$name: $(ls "$dir/$name" | tr '\n' ' ')"
done < "$dir/cases.txt"
