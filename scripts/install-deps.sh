#!/usr/bin/env bash
# Installs the Debian 12 packages AVIN-OMPL needs. Idempotent: installs only what is missing.
# Usage: scripts/install-deps.sh            (as root, or with sudo available)
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config
  libompl-dev ompl-demos            # OMPL 1.5.2 and ompl_benchmark_statistics
  libtorch-dev libopenblas0-pthread # LibTorch 1.13 (CPU); OpenBLAS, dropped by --no-install-recommends
  libfcl-dev libeigen3-dev
  libboost-dev libboost-graph-dev libboost-program-options-dev libboost-serialization-dev
  libboost-filesystem-dev libboost-system-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libstb-dev
  python3-matplotlib
  clang libclang-rt-14-dev          # scripts/fuzz.sh: libFuzzer targets (fuzzer, ASan and UBSan runtimes)
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
