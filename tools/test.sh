#!/usr/bin/env bash
# The whole test suite: set up, cargo test (unit, verification, header drift), then the C and
# Fortran examples through CMake/ctest. Shares one cargo target directory between both.
set -euo pipefail
cd "$(dirname "$0")/.."
source tools/setup.sh
cargo test --release
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j 2
(cd build && ctest --output-on-failure)
