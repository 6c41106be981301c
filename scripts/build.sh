#!/usr/bin/env bash
# Configures and builds hytrack (Release) into build/ with two jobs. The Python module is built
# for Debian's python3 (which has python3-numpy and python3-pytest), not a python3 that happens to
# be first on PATH.
set -euo pipefail
cd "$(dirname "$(readlink -f "$0")")/.."
python_args=()
[ -x /usr/bin/python3 ] && python_args=(-DPython3_EXECUTABLE=/usr/bin/python3)
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release "${python_args[@]}"
cmake --build build -j2
