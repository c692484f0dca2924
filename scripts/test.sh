#!/usr/bin/env bash
# The test command (README, `.ci/run`): installs what the output checks need, then runs every
# test of the workspace for real. Extra arguments go to `cargo test` (e.g. `--test vtk_output`).
# The tests run in the release profile, so this reuses every dependency the README's first command
# (`cargo run --release`) built; the checks each topology event makes stay on in them through
# epivm-core's `invariant-checks` feature (the root package's dev-dependency).
#
# - Python with `vtk` in `.venv/` (tests/vtk_output.rs, tests/exact_volumes.rs, writers/tests/):
#   EPIVM_VTK_PYTHON, unless it is already set.
# - ParaView's `pvpython` (Debian's `paraview`; tests/exact_volumes.rs, writers/tests/):
#   EPIVM_PVPYTHON, unless it is already set.
# - DejaVu Sans for the text of the PNG plots (src/plot.rs).
# Debian packages are installed with apt-get (as root, or through sudo). Plain `cargo test
# [--release] --workspace` runs the rest and reports the tests needing a missing tool as
# ignored, with why.
set -euo pipefail
cd "$(dirname "$0")/.."

as_root() {
    if [ "$(id -u)" -eq 0 ]; then "$@"; else sudo "$@"; fi
}
apt_updated=
apt_install() {
    if [ -z "$apt_updated" ]; then as_root apt-get update -qq; apt_updated=1; fi
    as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "$@" >/dev/null
}

if [ -z "${EPIVM_VTK_PYTHON:-}" ]; then
    if [ ! -x .venv/bin/python ] || ! .venv/bin/python -c "import vtk" 2>/dev/null; then
        python3 -m venv .venv
        .venv/bin/pip install --quiet --disable-pip-version-check vtk
    fi
    export EPIVM_VTK_PYTHON="$PWD/.venv/bin/python"
fi

if [ -z "${EPIVM_PVPYTHON:-}" ]; then
    command -v pvpython >/dev/null || apt_install paraview
    EPIVM_PVPYTHON="$(command -v pvpython)"
    export EPIVM_PVPYTHON
fi

if [ ! -f /usr/share/fonts/truetype/dejavu/DejaVuSans.ttf ] && [ -z "${EPIVM_FONT:-}" ]; then
    apt_install fonts-dejavu-core
fi

"$EPIVM_VTK_PYTHON" -c "import vtk" || { echo "EPIVM_VTK_PYTHON=$EPIVM_VTK_PYTHON has no vtk" >&2; exit 1; }
echo "VTK: $EPIVM_VTK_PYTHON, ParaView: $EPIVM_PVPYTHON"
cargo test --release --workspace "$@"
