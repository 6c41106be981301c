#!/usr/bin/env bash
# Builds the manual into build/docs/html (open build/docs/html/index.html): the C++ API from
# Doxygen's XML, the figures the pages show (docs/make_figures.sh), then Sphinx with warnings as
# errors and every internal link checked. Needs a build (scripts/build.sh) for the program, the
# Python module and the figures. `scripts/docs.sh --examples` also runs every example of the
# README and the manual (docs/run_examples.py).
set -euo pipefail
cd "$(dirname "$(readlink -f "$0")")/.."
build=build
cmake --build "$build" --target docs
if [ -s "$build/docs/doxygen-warnings.log" ]; then
  cat "$build/docs/doxygen-warnings.log"; echo "docs: Doxygen warnings"; exit 1
fi
if [ "${1:-}" = "--examples" ]; then
  /usr/bin/python3 docs/run_examples.py --build "$build"
fi
docs/make_figures.sh "$build"
export HYTRACK_BUILD_DIR="$PWD/$build"
# -W: a warning is an error; -n: every cross-reference must resolve; -E: no stale environment.
/usr/bin/python3 -m sphinx -W --keep-going -n -E -q -b html docs "$build/docs/html"
# MathJax from Debian's libjs-mathjax, so that the manual renders its equations offline.
ln -sfn /usr/share/javascript/mathjax "$build/docs/html/_static/mathjax"
echo "docs: the manual is in $build/docs/html/index.html"
