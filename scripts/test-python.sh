#!/usr/bin/env bash
# The Python half of the test suite: `pip install .` into a fresh venv (with the system
# site-packages, so numpy/pytest/matplotlib from scripts/install-deps.sh are there), then
# pytest on tests/python, which also runs examples/*.py headless and checks their PNGs.
# Assumes scripts/install-deps.sh has run (scripts/test.sh runs it first).
# Env: PYTHON (default python3), VENV_DIR (default .venv-test), JOBS (default 2).
set -euo pipefail
cd "$(dirname "$0")/.."
PY="${PYTHON:-python3}"
VENV="${VENV_DIR:-.venv-test}"
export CMAKE_BUILD_PARALLEL_LEVEL="${JOBS:-2}"
export MPLBACKEND=Agg

rm -rf "$VENV"
"$PY" -m venv --system-site-packages "$VENV"
# No build isolation: scikit-build-core and pybind11 are installed by the dependency script,
# and the CMake build dir (build-pip/) is reused, so a second run recompiles only changes.
"$VENV/bin/python" -m pip install --no-build-isolation --disable-pip-version-check .
"$VENV/bin/python" -c 'import ccplan, sys; print("ccplan", ccplan.__version__, "from", ccplan.__file__)'
# Run from outside the source tree so only the installed package can be imported.
cd tests/python
exec "../../$VENV/bin/python" -m pytest -q -p no:cacheprovider .
