#!/usr/bin/env bash
# Draws the figures the README and the manual show into docs/figures/, from the program itself:
# the paper's comparison, the region of attraction, the saturation sweep and the arm.
# Usage: docs/make_figures.sh [BUILD_DIR]   (default: build)
set -euo pipefail
cd "$(dirname "$(readlink -f "$0")")/.."
hytrack="$(readlink -f "${1:-build}")/apps/hytrack"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
figures=docs/figures
mkdir -p "$figures"

"$hytrack" compare --out "$work/compare" > /dev/null
for f in fig2 fig3 d_eps_all impact_times phase_plane; do cp "$work/compare/$f.png" "$figures/$f.png"; done

"$hytrack" sweep --x1 0:5:26 --x2 -5:15:26 -j2 --out "$work/roa" > /dev/null 2>&1
for law in dissipative ideal pd; do cp "$work/roa/roa_$law.png" "$figures/roa_$law.png"; done

"$hytrack" sweep -j2 --set implementation.u_max=2:26:25 --out "$work/umax" > /dev/null 2>&1
cp "$work/umax/robustness_implementation.u_max.png" "$figures/robustness_implementation.u_max.png"

"$hytrack" simulate examples/scenarios/arm-floor.yaml --out "$work/arm" > /dev/null
cp "$work/arm/joints.png" "$figures/arm_joints.png"
cp "$work/arm/d_eps_all.png" "$figures/arm_d_eps.png"
echo "docs: figures in $figures"
