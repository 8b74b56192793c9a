#!/usr/bin/env bash
# Installs every Debian package grindforce needs to build, test and benchmark.
# Idempotent: packages already present are skipped, so a second run does nothing.
# Works as root on a fresh Debian 12 machine (uses sudo when run as another user).
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libyaml-cpp-dev libcli11-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  gnuplot-nox libpng-dev
  libmujoco-dev libqhull-dev liborocos-kdl-dev
  clang libclang-rt-14-dev clang-format
  libnlopt-cxx-dev
  pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib
  stress-ng
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ "${#missing[@]}" -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi

echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
