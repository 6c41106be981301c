#!/usr/bin/env bash
# Installs the built library to a temporary prefix, builds examples/minimal against it with
# find_package(hytrack) only, and runs it.
set -euo pipefail
cd "$(dirname "$(readlink -f "$0")")/.."
prefix=$(mktemp -d)
trap 'rm -rf "$prefix" build-minimal build-custom' EXIT
cmake --install build --prefix "$prefix" > /dev/null
cmake -S examples/minimal -B build-minimal -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build build-minimal -j2 > /dev/null
./build-minimal/minimal
echo "check-install: examples/minimal built against $prefix and ran"
# A user's own law, registered by name and compared with the built-in ones.
cmake -S examples/custom_controller -B build-custom -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build build-custom -j2 > /dev/null
./build-custom/custom_controller
echo "check-install: examples/custom_controller built against $prefix and ran"
