#!/usr/bin/env bash
# The whole test suite: set up, cargo test (unit, verification, header drift), then the C and
# Fortran examples through CMake/ctest. Shares one cargo target directory between both.
set -euo pipefail
cd "$(dirname "$0")/.."
source tools/setup.sh
# the serial build (no MPI) must keep compiling
cargo check --release --all-targets
# everything, with the MPI feature (tests/mpi.rs runs the runner under mpiexec on 1-4 ranks)
cargo test --release --features mpi
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DCEL3D_WITH_MPI=ON -DMPI_C_COMPILER="$MPICC" >/dev/null
cmake --build build -j 2
(cd build && ctest --output-on-failure)
