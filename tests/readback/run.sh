#!/usr/bin/env bash
# XDMF/HDF5 read-back test (issue 9): runs the Sod scene with field output every 0.05 s and
# reads the directory back with h5py + the XML parser (tests/readback/xdmf_readback.py) in a
# Python virtual environment this script creates (BUILD_DIR/venv; h5py and numpy from PyPI).
#   tests/readback/run.sh BUILD_DIR SOURCE_DIR CEL3D_BINARY
set -euo pipefail
build=$(realpath "$1"); src=$(realpath "$2"); bin=$(realpath "$3")
venv=$build/venv
if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c "import h5py, numpy" 2>/dev/null; then
  python3 -m venv "$venv"
  "$venv/bin/pip" install -q h5py numpy
fi
out=$build/readback_sod
rm -rf "$out"
sed -e 's|^dir = .*|dir = "unused"\nevery_time = 0.05|' "$src/scenes/verification/sod.toml" > "$build/readback_sod.toml"
"$bin" run "$build/readback_sod.toml" --out "$out" --quiet --threads 1
"$venv/bin/python" "$src/tests/readback/xdmf_readback.py" "$out"
