#!/usr/bin/env bash
# Installs every Debian 12 package voltex needs to build, run, test and benchmark.
# Run as root (or with sudo). Safe to run again: apt-get skips what is installed.
# mricron-data, invesalius-examples and libvolpack1-dev are for their real volumes (MRI
# brain, head CT, MRI head: third_party_notes/data.md), used by tests and benchmarks.
set -euo pipefail

packages=(
  build-essential cmake pkg-config ninja-build python3 python3-matplotlib
  libvulkan-dev mesa-vulkan-drivers vulkan-validationlayers vulkan-tools glslang-tools
  libglm-dev libglfw3-dev libimgui-dev
  libpng-dev zlib1g-dev libdeflate-dev nlohmann-json3-dev libgdcm-dev libtiff-dev
  libgtest-dev libbenchmark-dev
  libstb-dev libsquish-dev
  clang-14 llvm-14 libclang-rt-14-dev
  mricron-data invesalius-examples libvolpack1-dev
  xvfb xauth
)

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "voltex setup: installing ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
echo "voltex setup: all packages present"
