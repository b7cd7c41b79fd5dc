#!/usr/bin/env bash
# Installs every Debian package gpsplace needs, and nothing when they are all present.
# Idempotent: safe to run before every build. Needs root (or sudo) only when something is missing.
set -euo pipefail

packages=(
  cmake g++ make pkg-config git
  libeigen3-dev libode-dev libccd-dev liburdfdom-dev liburdfdom-headers-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib binutils-arm-none-eabi
  qemu-system-arm
  libyaml-cpp-dev libcli11-dev nlohmann-json3-dev libpng-dev
  libtorch-dev
  # An optimised BLAS for libtorch's fully connected layers: without it Debian resolves
  # libblas.so.3 to the reference BLAS, and FC1's matrix products dominate a CNN policy step.
  # The serial build keeps one thread per process (reproduce runs one process per core).
  libopenblas0-serial
  gnuplot-nox
  clang libclang-rt-14-dev
  python3 python3-numpy
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "gpsplace: installing Debian packages: ${missing[*]}" >&2
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
    echo "gpsplace: need root to install ${missing[*]}" >&2; exit 1
  fi
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
