#!/usr/bin/env bash
# Builds the Python package in a fresh venv (maturin, numpy and pytest from PyPI) and runs its tests
# against the CLI in target/release/mpao. Usage: python/test.sh [VENV_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
venv="${1:-target/python-venv}"
case "$venv" in /*) ;; *) venv="$PWD/$venv" ;; esac
rm -rf "$venv"
python3 -m venv "$venv"
export PATH="$venv/bin:$PATH"
# Bounded: a stalled registry fails the run instead of hanging it.
"$venv/bin/pip" install --quiet --timeout 60 --retries 2 "maturin>=1.9,<2" "numpy>=1.21" pytest "mypy>=1.10"
# The extension shares the workspace's target directory, so the crates built for the tests are reused.
CARGO_TARGET_DIR="$PWD/target" "$venv/bin/pip" install --quiet --no-build-isolation ./python
MPAO_BIN="$PWD/target/release/mpao" "$venv/bin/python" -m pytest -q python/tests
# The stubs name what the extension holds, with its parameters and defaults (run outside the
# source tree, so the installed package is the one checked).
(cd "$venv" && "$venv/bin/python" -m mypy.stubtest mpao._mpao mpao.types)
