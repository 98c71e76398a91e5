#!/usr/bin/env bash
# Forrestal 2003 / seed section 4: the six striking velocities at one resolution.
# Usage: bash tools/forrestal.sh [CELL_M] [OUT_DIR]   (default 0.016 m, output/forrestal2003)
# Prints one line per velocity: velocity, depth of penetration, status, cells, cycles, wall s.
set -euo pipefail
cd "$(dirname "$0")/.."
cell="${1:-0.016}"
out="${2:-output/forrestal2003}"
cargo build --release --quiet
for v in 139.3 200.0 250.0 283.7 336.6 378.6; do
  dir="$out/h$cell/v$v"
  ./target/release/cel3d run "scenes/forrestal2003/v$v.toml" --cell "$cell" --out "$dir" --quiet 2> "$dir.log" || true
  python3 - "$dir" "$v" <<'PY' || tail -2 "$dir.log"
import json, sys
d = json.load(open(sys.argv[1] + "/summary.json"))
p = d["projectile"]
print(f"{sys.argv[2]:>6} m/s  DOP {p['depth_of_penetration_m']:.4f} m  {p['status']:<8}  cells {d['cells']}  cycles {d['cycles']}  wall {d['wall_seconds']:.0f} s")
PY
done
