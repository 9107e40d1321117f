#!/usr/bin/env bash
# Installs meshio and h5py (PyPI) into a virtual environment on first use
# and prints the path of its python, for the test that reads talus's XDMF
# sidecars with meshio (tests/xdmf_readers.rs). The venv lives in
# $TALUS_MESHIO_VENV, default target/meshio-venv (or
# $CARGO_TARGET_DIR/meshio-venv), so reruns are fast.
# Exit status 1, with the reason on stderr, when it cannot be installed.

set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
VENV="${TALUS_MESHIO_VENV:-${CARGO_TARGET_DIR:-$ROOT/target}/meshio-venv}"
PY="$VENV/bin/python"

if [ ! -x "$PY" ] || ! "$PY" -c "import meshio, h5py" 2>/dev/null; then
    echo "meshio-venv: installing meshio and h5py into $VENV" >&2
    mkdir -p "$(dirname "$VENV")"
    if ! python3 -m venv "$VENV" >&2; then
        echo "meshio-venv: python3 -m venv failed (install python3-venv)" >&2
        exit 1
    fi
    if ! "$VENV/bin/pip" install -q meshio h5py >&2; then
        echo "meshio-venv: pip install meshio h5py failed (no network?)" >&2
        exit 1
    fi
fi
echo "$PY"
