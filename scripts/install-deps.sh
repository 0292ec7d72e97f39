#!/usr/bin/env bash
# Installs every dependency of ccplan on Debian 12 (bookworm). Idempotent: re-running
# it only re-checks what is already there. Needs root (or sudo).
set -euo pipefail

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

PACKAGES=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev libompl-dev libfcl-dev libccd-dev libassimp-dev liboctomap-dev
  libboost-serialization-dev libboost-filesystem-dev libboost-system-dev libode-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  nlohmann-json3-dev libcli11-dev
  pybind11-dev python3-dev python3-venv python3-pip
  clang libclang-rt-14-dev
  libegl1 libegl-mesa0 libgl1-mesa-dri
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update
  $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
fi

# Python build and test tools for the bindings (scikit-build-core builds `pip install .`).
PY="${PYTHON:-python3}"
"$PY" -m pip install --quiet --upgrade \
  "scikit-build-core>=0.8" "pybind11>=2.10" numpy pytest matplotlib
