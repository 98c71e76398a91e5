#!/usr/bin/env bash
# Demo: a penetration result in pictures, from a fresh clone (issue 9). Installs the system
# packages (tools/setup.sh), builds the runner, shoots the 13 kg CRH-3 ogive into the
# hjc-23mpa target at 378.6 m/s (scenes/forrestal2003/v378.6.toml, seed section 4) on a coarse
# grid, and plots the result with h5py + matplotlib from a Python virtual environment it makes
# (output/venv, packages from PyPI).
#   bash tools/demo_penetration.sh [CELL_M]   (default 0.032 m: about 4,000 cells, under a
#                                              minute on 2 cores; 0.016 m for the
#                                              docs/VALIDATION.md resolution, minutes)
# Writes output/demo-penetration/: v378.6/ (fields.xmf for ParaView, history.csv,
# summary.json), slice.png (density and damage in the symmetry plane at the end),
# forrestal_depth.png (the depth against the Forrestal equation) and
# forrestal_deceleration.png (the filtered deceleration history).
set -euo pipefail
cd "$(dirname "$0")/.."
cell="${1:-0.032}"
source tools/setup.sh
cargo build --release --quiet --bin cel3d
out=output/demo-penetration
mkdir -p "$out"
./target/release/cel3d run scenes/forrestal2003/v378.6.toml --cell "$cell" --out "$out/v378.6"
venv=output/venv
if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c "import h5py, numpy, matplotlib" 2>/dev/null; then
  python3 -m venv "$venv"
  "$venv/bin/pip" install -q h5py numpy matplotlib
fi
# the target model's static resistance, for the second reference curve (docs/VALIDATION.md)
r=$(./target/release/cel3d cavity-expansion --material hjc-23mpa | sed -n 's/^R = \([0-9.e+-]*\) Pa.*/\1/p')
"$venv/bin/python" tools/plot_slice.py "$out/v378.6" "$out/slice.png"
"$venv/bin/python" tools/plot_forrestal.py "$out" "$r" "$out" "cel3d ($cell m cells, quarter model)"
echo "pictures: $out/slice.png $out/forrestal_depth.png $out/forrestal_deceleration.png"
echo "fields: open $out/v378.6/fields.xmf in ParaView"
