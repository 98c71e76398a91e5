#!/usr/bin/env bash
# Machine memory bandwidth (STREAM-style triad), C + OpenMP, for docs/PERFORMANCE.md.
# Usage: bash benches/reference/run.sh [ELEMENTS (default 2^25)] [THREADS (default all cores)]
# Needs gcc (apt: gcc). `cel3d bench` measures the same triad in Rust in its own run.
set -euo pipefail
cd "$(dirname "$0")"
out="${TMPDIR:-/tmp}/cel3d_triad"
gcc -O3 -march=native -fopenmp triad.c -o "$out"
OMP_NUM_THREADS="${2:-$(nproc)}" "$out" "${1:-33554432}"
