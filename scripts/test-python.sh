#!/usr/bin/env bash
# The Python half of the test suite: `pip install .[test,...]` into the virtual environment that
# scripts/install-deps.sh made (.venv, Debian's python3), then pytest on tests/python, which also
# runs examples/*.py headless and checks their PNGs. It fails unless pytest ran every test
# function of tests/python (a collection error or a missing extra cannot pass silently); a
# skipped test fails it too unless CCPLAN_ALLOW_SKIPS=1.
# Env: VENV_DIR (default .venv), JOBS (default 2), CCPLAN_PY_EXTRAS (default: every extra of
# pyproject.toml, comma-separated).
set -euo pipefail
cd "$(dirname "$0")/.."
VENV="${VENV_DIR:-.venv}"
EXTRAS="${CCPLAN_PY_EXTRAS:-}"
export CMAKE_BUILD_PARALLEL_LEVEL="${JOBS:-2}"
export MPLBACKEND=Agg
if [ ! -x "$VENV/bin/python" ]; then
  echo "test-python: no virtual environment at $VENV: run scripts/install-deps.sh first" >&2
  exit 2
fi
# Every extra by default; one that pyproject.toml does not define is an error, not a warning.
EXTRAS="$("$VENV/bin/python" - "$EXTRAS" <<'PY'
import sys, tomllib
with open("pyproject.toml", "rb") as f:
    known = tomllib.load(f)["project"].get("optional-dependencies", {})
asked = [e for e in sys.argv[1].split(",") if e] or list(known)
unknown = [e for e in asked if e not in known]
if unknown:
    sys.exit(f"test-python: pyproject.toml defines no extra {unknown} (known: {list(known)})")
print(",".join(asked))
PY
)"
# No build isolation: the build tools are in the venv, and the CMake build dir (build-pip/) is
# reused, so a second run recompiles only changes.
"$VENV/bin/python" -m pip install --quiet --no-build-isolation --disable-pip-version-check ".[${EXTRAS}]"
"$VENV/bin/python" -c 'import ccplan, sys; print("ccplan", ccplan.__version__, "from", ccplan.__file__)'
REPORT="$(mktemp -d)/pytest.xml"
# Run from outside the source tree so only the installed package can be imported.
( cd tests/python && "../../$VENV/bin/python" -m pytest -q -p no:cacheprovider -rs --junitxml="$REPORT" . )
# Every test function must have run: count them in the sources (parametrised ones run at least
# once each) and compare with what pytest reports.
"$VENV/bin/python" - "$REPORT" <<'PY'
import ast, os, pathlib, sys
import xml.etree.ElementTree as ET
suite = ET.parse(sys.argv[1]).getroot()
suite = suite if suite.tag == "testsuite" else suite.find("testsuite")
tests, failures, errors, skipped = (int(suite.get(k, 0)) for k in ("tests", "failures", "errors", "skipped"))
defined = 0
for f in pathlib.Path("tests/python").glob("test_*.py"):
    for node in ast.walk(ast.parse(f.read_text())):
        if isinstance(node, ast.FunctionDef) and node.name.startswith("test_"):
            defined += 1
ran = tests - skipped
print(f"test-python: {defined} test functions defined, {tests} collected, {ran} ran, {skipped} skipped")
if tests < defined or errors or failures:
    sys.exit("test-python: pytest collected fewer tests than tests/python defines, or some failed")
if skipped and os.environ.get("CCPLAN_ALLOW_SKIPS") != "1":
    sys.exit("test-python: tests were skipped (see the reasons above); set CCPLAN_ALLOW_SKIPS=1 to accept that")
PY
