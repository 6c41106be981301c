#!/usr/bin/env bash
# Quick start 2: install, build, and run the whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh
ctest --test-dir build --output-on-failure -j2
# The API reference builds without a warning (Doxygen; build/docs/html).
cmake --build build --target docs
if [ -s build/docs/warnings.log ]; then cat build/docs/warnings.log; echo "docs: Doxygen warnings"; exit 1; fi
echo "docs: API reference in build/docs/html, no warnings"
scripts/check-install.sh
scripts/test-sanitizers.sh
scripts/test-fuzz.sh
