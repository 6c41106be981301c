#!/usr/bin/env bash
# Builds the libFuzzer harnesses with clang (ASan + UBSan + libFuzzer, build-fuzz/) and runs each
# for a bounded time on a copy of its committed seed corpus; any crash, leak or sanitizer report
# fails. FUZZ_SECONDS (default 30) bounds each harness.
set -euo pipefail
cd "$(dirname "$(readlink -f "$0")")/.."
seconds=${FUZZ_SECONDS:-30}
CC=clang CXX=clang++ cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DHYTRACK_BUILD_FUZZERS=ON -DHYTRACK_BUILD_TESTS=OFF -DHYTRACK_BUILD_APPS=OFF \
  -DHYTRACK_BUILD_BENCH=OFF -DHYTRACK_BUILD_PYTHON=OFF > /dev/null
cmake --build build-fuzz -j2 --target scenario_fuzzer expression_fuzzer > /dev/null
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for harness in scenario expression; do
  cp -r "fuzz/corpus/$harness" "$work/$harness"
  UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 ASAN_OPTIONS=detect_leaks=1 \
    "build-fuzz/fuzz/${harness}_fuzzer" "$work/$harness" -max_total_time="$seconds" \
    -max_len=4096 -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$work/" \
    2> "$work/$harness.log" || { tail -50 "$work/$harness.log"; exit 1; }
  grep -E "stat::number_of_executed_units|Done" "$work/$harness.log" | tr '\n' ' '
  echo "<- ${harness}_fuzzer: clean for ${seconds} s"
done
