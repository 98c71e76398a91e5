#!/usr/bin/env bash
# Strong scaling on this machine (docs/SCALING.md): the same scene on 1 rank x 1 thread,
# 1 rank x 2 threads and 2 ranks x 1 thread, REPEATS times each (default 3), median wall time of
# the stepping (summary.json wall_seconds of rank 0), efficiency against 1x1, and the halo bytes
# rank 0 sent per cycle. Cases: the gas Sedov octant at 64^3 to t = 0.05 and the Forrestal
# 139.3 m/s shot at 16 mm cells for 0.5 ms (projectile, HJC, hourglass control, graded mesh).
#
#   bash tools/scaling.sh [REPEATS]
set -euo pipefail
cd "$(dirname "$0")/.."
source tools/setup.sh
repeats=${1:-3}
cargo build --release --features mpi --bin cel3d >/dev/null 2>&1
bin=target/release/cel3d
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
sed -e 's/^end_time = 1.0$/end_time = 0.05/' scenes/verification/sedov.toml >"$work/sedov.toml"
sed -e 's/^end_time = 0.03$/end_time = 0.0005/' -e 's/^every_time = 5.0e-4$/every_time = 1.0/' \
  scenes/forrestal2003/v139.3.toml >"$work/forrestal.toml"
printf '%-22s %-8s %8s %7s %12s %10s %14s\n' case config cells cycles "median_s" efficiency "halo_kB/cycle"
for c in sedov:"" forrestal:"--cell 0.016"; do
  name=${c%%:*}; extra=${c#*:}
  base=""
  for cfg in 1x1 1x2 2x1; do
    ranks=${cfg%x*}; threads=${cfg#*x}
    times=()
    for r in $(seq "$repeats"); do
      out="$work/$name-$cfg-$r"
      # shellcheck disable=SC2086
      RAYON_NUM_THREADS=$threads mpiexec -n "$ranks" "$bin" run "$work/$name.toml" --out "$out" \
        --threads "$threads" --quiet $extra >"$out.log" 2>&1
      times+=("$(python3 -c "import json;print(json.load(open('$out/summary.json'))['wall_seconds'])")")
    done
    med=$(printf '%s\n' "${times[@]}" | sort -g | awk '{a[NR]=$1} END{print a[int((NR+1)/2)]}')
    [ -z "$base" ] && base=$med
    read -r cells cycles halo < <(python3 -c "
import json; s=json.load(open('$work/$name-$cfg-1/summary.json'))
print(s['cells'], s['cycles'], s['halo_bytes_sent_by_rank0']/max(s['cycles'],1)/1e3)")
    eff=$(python3 -c "print(f'{$base/($med*$ranks*$threads):.2f}')")
    printf '%-22s %-8s %8s %7s %12.2f %10s %14.1f\n' "$name" "${ranks}r x ${threads}t" "$cells" "$cycles" "$med" "$eff" "$halo"
  done
done
