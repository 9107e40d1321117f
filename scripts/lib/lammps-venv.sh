#!/usr/bin/env bash
# Installs stock LAMMPS (PyPI package "lammps[mpi]", with the SPH package)
# into a virtual environment on first use and prints the path of its `lmp`.
# The venv lives in $TALUS_LAMMPS_VENV, default target/lammps-venv (or
# $CARGO_TARGET_DIR/lammps-venv), so reruns are fast. Run `lmp` with
# LD_LIBRARY_PATH=<venv>/lib (the MPI library of the wheel).
# Exit status 1, with the reason on stderr, when it cannot be installed.

set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
VENV="${TALUS_LAMMPS_VENV:-${CARGO_TARGET_DIR:-$ROOT/target}/lammps-venv}"
LMP="$VENV/bin/lmp"

if [ ! -x "$LMP" ] || ! LD_LIBRARY_PATH="$VENV/lib" "$LMP" -h 2>/dev/null | grep "sph/taitwater" >/dev/null; then
    echo "lammps-venv: installing stock LAMMPS into $VENV" >&2
    mkdir -p "$(dirname "$VENV")"
    if ! python3 -m venv "$VENV" >&2; then
        echo "lammps-venv: python3 -m venv failed (install python3-venv)" >&2
        exit 1
    fi
    if ! "$VENV/bin/pip" install -q "lammps[mpi]" >&2; then
        echo "lammps-venv: pip install \"lammps[mpi]\" failed (no network?)" >&2
        exit 1
    fi
    if ! LD_LIBRARY_PATH="$VENV/lib" "$LMP" -h 2>/dev/null | grep "sph/taitwater" >/dev/null; then
        echo "lammps-venv: $LMP has no SPH package" >&2
        exit 1
    fi
fi
echo "$LMP"
