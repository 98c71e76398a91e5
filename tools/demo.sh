#!/usr/bin/env bash
# Demo: set up, build, and run the Sod shock tube and a 32^3 Sedov blast with the cel3d runner.
# Output (HDF5 + XDMF for ParaView, history.csv, summary.json) goes to output/.
set -euo pipefail
cd "$(dirname "$0")/.."
source tools/setup.sh
cargo build --release --bin cel3d
./target/release/cel3d run scenes/verification/sod.toml --out output/sod
sed 's/cells = 64/cells = 32/' scenes/verification/sedov.toml > output/sedov32.toml
./target/release/cel3d run output/sedov32.toml --out output/sedov32
echo "open output/sedov32/fields.xmf in ParaView"
