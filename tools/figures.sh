#!/usr/bin/env bash
# Regenerates the PNG figures in docs/img from runner outputs (issue 9):
#   forrestal_depth.png, forrestal_deceleration.png  (tools/plot_forrestal.py)
#   forrestal_slice_v378.6.png                       (tools/plot_slice.py)
#   convergence.png, error_vs_cost.png               (tools/convergence.py, ~12 min)
#   rc_slab_residual.png                             (tools/plot_rc_slab.py, from the runs of
#                                                     bash tools/rc_slab.sh 0.02, ~40 min)
#   rc_slab_residual_10mm.png                        (tools/plot_rc_slab.py --table, from the
#                                                     measured rows in docs/data/rc_slab_residual.csv)
#   rc_slab_fc.png, rc_slab_thickness.png            (tools/plot_rc_slab_series.py --table, from
#                                                     the measured rows in docs/data/rc_slab_series.csv:
#                                                     the 14 mm series and the 20 mm half-cell ones)
#
#   bash tools/figures.sh [RUN_ROOT]     (default output/forrestal2003/h0.016)
#
# Runs the six Forrestal shots at 16 mm first (bash tools/forrestal.sh 0.016, about 40 min on
# 2 cores) if RUN_ROOT lacks them. Needs matplotlib and h5py (pip install matplotlib h5py).
set -euo pipefail
cd "$(dirname "$0")/.."
root=${1:-output/forrestal2003/h0.016}
for v in 139.3 200.0 250.0 283.7 336.6 378.6; do
  if [ ! -f "$root/v$v/summary.json" ]; then
    bash tools/forrestal.sh 0.016
    break
  fi
done
# the hjc-23mpa static resistance from the cavity-expansion reference (docs/VALIDATION.md)
r=$(cargo run --release -q -- cavity-expansion --material hjc-23mpa | sed -n 's/^R = \([0-9.e+-]*\) Pa.*/\1/p')
python3 tools/plot_forrestal.py "$root" "$r" docs/img
python3 tools/plot_slice.py "$root/v378.6" docs/img/forrestal_slice_v378.6.png
cargo build --release --lib --bin cel3d -q
python3 tools/convergence.py --out docs/img
if [ ! -f output/rc-slab/h0.02/v1500/summary.json ]; then
  bash tools/rc_slab.sh 0.02
fi
python3 tools/plot_rc_slab.py output/rc-slab/h0.02 --out docs/img/rc_slab_residual.png
python3 tools/plot_rc_slab.py --table docs/data/rc_slab_residual.csv --out docs/img/rc_slab_residual_10mm.png
python3 tools/plot_rc_slab_series.py --table docs/data/rc_slab_series.csv --out-fc docs/img/rc_slab_fc.png \
  --out-thickness docs/img/rc_slab_thickness.png
ls -l docs/img/*.png
