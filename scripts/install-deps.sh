#!/usr/bin/env bash
# Installs the Debian packages hytrack needs, only those missing. Run as root (or with sudo).
set -euo pipefail
packages=(
  build-essential cmake pkg-config
  libsundials-dev libeigen3-dev
  libgtest-dev googletest libbenchmark-dev
  libcli11-dev nlohmann-json3-dev libyaml-cpp-dev libmuparser-dev
  gnuplot-nox python3 python3-numpy python3-scipy valgrind
  libopenmpi-dev openmpi-bin libmatio-dev
  liborocos-kdl-dev liburdfdom-dev
  pybind11-dev python3-dev python3-pytest python3-matplotlib
  clang libclang-rt-14-dev
  doxygen python3-sphinx python3-myst-parser python3-breathe python3-sphinx-rtd-theme libjs-mathjax
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing: ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
