#!/usr/bin/env bash
# Installs every dependency of ccplan on Debian 12 (bookworm): Debian's packages for the C++
# core and the tools, and a Python virtual environment (.venv) for the Python module and its
# tests. Idempotent: re-running it only re-checks what is already there. Needs root (or sudo)
# for apt-get.
set -euo pipefail
cd "$(dirname "$0")/.."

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
  chromium chromium-driver fonts-liberation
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

# Python: a virtual environment of Debian's own python3 (PEP 668 forbids pip outside one), with
# everything pyproject.toml names: the build tools of [build-system] (for `pip install
# --no-build-isolation .`), the package's dependencies and those of every optional extra (test,
# viz, sim, dask, ...). pyproject.toml is the one list; scripts/test-python.sh then installs
# ccplan itself into the same environment. The C++ build also reads plotly.min.js from it (the
# CLI's view.html). Env: PYTHON (default /usr/bin/python3), VENV_DIR (default .venv).
PY="${PYTHON:-/usr/bin/python3}"
VENV="${VENV_DIR:-.venv}"
if [ ! -x "$VENV/bin/python" ]; then
  "$PY" -m venv "$VENV"
fi
mapfile -t PY_REQUIRES < <("$VENV/bin/python" -c '
import tomllib
with open("pyproject.toml", "rb") as f:
    t = tomllib.load(f)
req = t["build-system"]["requires"] + t["project"].get("dependencies", [])
for extra in t["project"].get("optional-dependencies", {}).values():
    req += extra
print("\n".join(dict.fromkeys(req)))')
"$VENV/bin/python" -m pip install --quiet --disable-pip-version-check "${PY_REQUIRES[@]}"
