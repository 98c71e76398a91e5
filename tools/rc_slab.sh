#!/usr/bin/env bash
# Seed section 5 / issue 6: the reinforced- and plain-slab perforation series at one resolution.
# Usage: bash tools/rc_slab.sh [CELL_M] [OUT_DIR] [SCENE ...]
#   default 0.02 m, output/rc-slab, every scene of scenes/rc-slab/ (v*.toml, plain-v*.toml).
# Runs two scenes at a time (CEL3D_JOBS, default 2) on one thread each (this machine has 2
# cores), then prints one line per scene: striking and residual velocity, status, exit time, cells, cycles, wall time, energy
# balance, largest bar displacement and plastic strain.
# CEL3D_CONTROLS="contact_band = 0.5, exclusion_paid = 1" runs copies of the scenes with those
# [controls] appended (docs/VALIDATION.md, "Contact band"; the scenes have no [controls] table).
set -euo pipefail
cd "$(dirname "$0")/.."
cell="${1:-0.02}"
out="${2:-output/rc-slab}"
shift $(( $# > 2 ? 2 : $# )) || true
scenes=("$@")
if [ ${#scenes[@]} -eq 0 ]; then
  scenes=(scenes/rc-slab/v1200.toml scenes/rc-slab/plain-v1200.toml scenes/rc-slab/v1300.toml
          scenes/rc-slab/plain-v1300.toml scenes/rc-slab/v1400.toml scenes/rc-slab/plain-v1400.toml
          scenes/rc-slab/v1500.toml scenes/rc-slab/plain-v1500.toml)
fi
cargo build --release --quiet
mkdir -p "$out/h$cell"
bin="$out/h$cell/cel3d.bin"
cp target/release/cel3d "$bin"
if [ -n "${CEL3D_CONTROLS:-}" ]; then
  mkdir -p "$out/h$cell/scenes"
  copies=()
  for s in "${scenes[@]}"; do
    c="$out/h$cell/scenes/$(basename "$s")"
    { cat "$s"; printf '\n[controls]\n'; printf '%s\n' "${CEL3D_CONTROLS//, /$'\n'}"; } > "$c"
    copies+=("$c")
  done
  scenes=("${copies[@]}")
fi
# two runs at a time (CEL3D_JOBS), one thread each, in the order given
printf '%s\n' "${scenes[@]}" | xargs -P "${CEL3D_JOBS:-2}" -I{} sh -c \
  'd="$1/$(basename "$2" .toml)"; "$3" run "$2" --cell "$4" --threads 1 --out "$d" --quiet 2> "$d.log" || true' \
  sh "$out/h$cell" {} "$bin" "$cell"
python3 - "$out/h$cell" "${scenes[@]}" <<'PY'
import json, os, sys, tomllib
root = sys.argv[1]
print("| scene | V0 (m/s) | residual (m/s) | status | exit (ms) | cells | particles | cycles | wall (s) | rebar kernel (s, share) | particle-updates/s | energy | bar displacement (mm) | bar plastic strain |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for scene in sys.argv[2:]:
    name = os.path.basename(scene)[:-5]
    try:
        d = json.load(open(f"{root}/{name}/summary.json"))
    except OSError:
        print(f"| {name} | failed: see {root}/{name}.log |")
        continue
    p = d["projectile"]
    v0 = sum(x * x for x in tomllib.load(open(scene, "rb"))["projectile"]["velocity"]) ** 0.5
    res = p["residual_velocity_m_s"]
    ex = p["exit_time_s"]
    rb = d.get("rebar") or {}
    n = rb.get("particles", 0)
    # the runner's kernel table (stderr): "  rebar   12.3 s   10.1%"
    t_rebar, share = 0.0, "0%"
    for line in open(f"{root}/{name}.log"):
        w = line.split()
        if len(w) == 4 and w[0] == "rebar" and w[2] == "s":
            t_rebar, share = float(w[1]), w[3]
    rate = f"{n * d['cycles'] / t_rebar:.3e}" if t_rebar > 0 else "-"
    speed = sum(x * x for x in p["velocity_m_s"]) ** 0.5
    if res is not None:
        rtext = f"{res:.1f}"
    elif p["status"] == "stopped":
        rtext = f"0 (at rest {p['depth_of_penetration_m']:.3f} m deep)"
    else:
        rtext = f"({speed:.1f} at end, tip {p['depth_now_m']:.3f} m deep)"
    print(f"| {name} | {v0:.0f} | {rtext} | {p['status']} | {'-' if ex is None else f'{ex*1e3:.3f}'} | {d['cells']} | {n} | {d['cycles']} | {d['wall_seconds']:.0f} | {t_rebar:.1f} ({share}) | {rate} | {100*d['energy_relative_error']:+.1f}% | {rb.get('max_displacement_m', 0)*1e3:.1f} | {rb.get('max_plastic_strain', 0):.2f} |")
PY
