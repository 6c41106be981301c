#!/usr/bin/env bash
# Quick start 1: install, build, and run the main job: the controller comparison on the paper's
# example (writes out/compare/). Extra arguments go to `hytrack compare`.
set -euo pipefail
cd "$(dirname "$(readlink -f "$0")")/.."
scripts/install-deps.sh
scripts/build.sh
./build/apps/hytrack compare "$@"
