#!/usr/bin/env bash
# Quick start 2: install, build, and run the whole test suite.
set -euo pipefail
cd "$(dirname "$(readlink -f "$0")")/.."
scripts/install-deps.sh
scripts/build.sh
ctest --test-dir build --output-on-failure -j2
# The manual builds without a warning, and every example in it and in the README runs.
scripts/docs.sh --examples
scripts/check-install.sh
scripts/test-sanitizers.sh
scripts/test-fuzz.sh
