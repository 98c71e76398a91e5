#!/usr/bin/env bash
# Kill test (issue 8): a runner killed with SIGKILL at random moments always leaves only
# complete files, and --restart from the newest checkpoint finishes with the same result as an
# uninterrupted run.
#
#   tools/kill_test.sh [KILLS] [CEL3D_BINARY]     (default 20 kills, target/release/cel3d)
#
# Scene: the Sedov octant at 40^3 with field output every 0.1 s and a checkpoint every 20
# cycles. After every kill: each fields_*.h5 must open (h5dump -H), each checkpoint must pass
# `cel3d checkpoint-info`, fields.xmf must be well-formed XML, history.csv must have equal
# column counts and summary.json must parse. At the end the final fields, history.csv and
# fields.xmf must be byte-identical to the uninterrupted run's (cmp).
set -euo pipefail
cd "$(dirname "$0")/.."
kills=${1:-20}
bin=$(realpath "${2:-target/release/cel3d}")
work=$(mktemp -d /tmp/cel3d_kill.XXXXXX)
trap 'rm -rf "$work"' EXIT
sed -e 's/cells = 64/cells = 40/g' -e 's|^dir = .*|dir = "unused"\nevery_time = 0.1|' \
  scenes/verification/sedov.toml > "$work/scene.toml"
run() { exec "$bin" run "$work/scene.toml" --threads 2 --quiet --checkpoint-every 20 "$@"; }

check_complete() {
  local d=$1 f
  for f in "$d"/fields_*.h5; do
    [ -e "$f" ] || continue
    h5dump -H "$f" >/dev/null 2>&1 || { echo "incomplete HDF5 file $f"; return 1; }
  done
  for f in "$d"/checkpoint_*.cel3d; do
    [ -e "$f" ] || continue
    "$bin" checkpoint-info "$f" >/dev/null || { echo "bad checkpoint $f"; return 1; }
  done
  if [ -e "$d/history.csv" ]; then
    awk -F, 'NR==1{n=NF} NF!=n{bad=1} END{exit bad}' "$d/history.csv" || { echo "ragged history.csv"; return 1; }
  fi
  if [ -e "$d/summary.json" ]; then
    python3 -c 'import json,sys; json.load(open(sys.argv[1]))' "$d/summary.json" || { echo "bad summary.json"; return 1; }
  fi
  if [ -e "$d/fields.xmf" ]; then
    python3 -c 'import sys, xml.dom.minidom as m; m.parse(sys.argv[1])' "$d/fields.xmf" || { echo "bad fields.xmf"; return 1; }
  fi
}

start=$(date +%s)
(run --out "$work/ref" 2>/dev/null)
ref_s=$(( $(date +%s) - start ))
echo "uninterrupted run: ${ref_s} s, $(ls "$work"/ref/fields_*.h5 | wc -l) field files"

mkdir -p "$work/k"
done_early=0
for n in $(seq 1 "$kills"); do
  latest=$(ls "$work"/k/checkpoint_*.cel3d 2>/dev/null | sort | tail -1 || true)
  extra=()
  [ -n "$latest" ] && extra=(--restart "$latest")
  # exec: $! is the runner itself, not a subshell around it
  (run --out "$work/k" "${extra[@]}" 2>/dev/null) &
  pid=$!
  # a random moment between 0.2 and 2.0 s
  sleep "$(awk -v s="$RANDOM" 'BEGIN{srand(s); printf "%.2f", 0.2 + 1.8*rand()}')"
  if kill -KILL "$pid" 2>/dev/null; then
    wait "$pid" 2>/dev/null || true
  else
    wait "$pid" || true
    done_early=$((done_early + 1))
  fi
  check_complete "$work/k" || { echo "kill $n: FAILED"; exit 1; }
  latest=$(ls "$work"/k/checkpoint_*.cel3d 2>/dev/null | sort | tail -1 || true)
  echo "kill $n: files complete; newest checkpoint ${latest##*/}"
done
latest=$(ls "$work"/k/checkpoint_*.cel3d 2>/dev/null | sort | tail -1 || true)
extra=()
[ -n "$latest" ] && extra=(--restart "$latest")
(run --out "$work/k" "${extra[@]}" 2>/dev/null)
check_complete "$work/k"
fail=0
for f in "$work"/ref/fields_*.h5 "$work/ref/history.csv" "$work/ref/fields.xmf"; do
  g="$work/k/${f##*/}"
  if ! cmp -s "$f" "$g"; then
    echo "DIFFERS: ${f##*/}"
    fail=1
  fi
done
[ "$fail" = 0 ] || exit 1
echo "kill test passed: $kills kills ($done_early finished before the kill), final fields, history.csv and fields.xmf byte-identical to the uninterrupted run"
