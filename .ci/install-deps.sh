#!/usr/bin/env bash
# Installs every Debian 12 package Peduncle Studio needs to build, test and run.
# Needs root: run it as root, or as a user with sudo (it re-runs itself through sudo).
# Idempotent: packages already installed are left as they are.
set -euo pipefail

PACKAGES=(
  # toolchain
  build-essential cmake pkg-config git clang-format
  # libraries
  libpcl-dev libvtk9-qt-dev qtbase5-dev libqt5charts5-dev libqt5opengl5-dev libeigen3-dev
  libsvm-dev libcli11-dev nlohmann-json3-dev zlib1g-dev libpng-dev liblzf-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev python3 python3-sklearn
  # the Python module (pybind11 + numpy), its tests and example; the Debian package (cpack)
  python3-dev python3-pybind11 python3-numpy python3-pytest python3-open3d python3-matplotlib
  dpkg-dev file
  # GUI tests and screenshots without a display
  xvfb xauth xdotool x11-utils imagemagick libgl1-mesa-dri fonts-dejavu-core time
  # the one-node Slurm cluster of tests/slurm (array jobs on localhost)
  slurm-wlm munge iproute2
)

if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then
    echo "install-deps: not root, re-running through sudo" >&2
    exec sudo --preserve-env=DEBIAN_FRONTEND bash "$0" "$@"
  fi
  echo "install-deps: this script installs Debian packages and needs root (or sudo)." >&2
  exit 1
fi

export DEBIAN_FRONTEND=noninteractive
missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages already installed"
  exit 0
fi
echo "install-deps: installing ${#missing[@]} packages: ${missing[*]}"
apt-get update
apt-get install -y "${missing[@]}"
echo "install-deps: done"
