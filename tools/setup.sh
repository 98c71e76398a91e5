#!/usr/bin/env bash
# Installs the system packages cel3d needs on Debian 12 (as root), if any is missing.
# The Rust toolchain (cargo >= 1.89, edition 2024) must already be on PATH.
set -euo pipefail
# MPI: MPICH (runs as root and oversubscribed without flags); libclang-dev for rsmpi's bindgen
pkgs=(gfortran cmake pkg-config libhdf5-dev hdf5-tools valgrind python3-venv mpich libmpich-dev libclang-dev)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
if ! command -v cargo >/dev/null 2>&1; then
  [ -x "$HOME/.cargo/bin/cargo" ] && export PATH="$HOME/.cargo/bin:$PATH"
fi
command -v cargo >/dev/null 2>&1 || { echo "setup: cargo (Rust >= 1.89) not found on PATH" >&2; exit 1; }
# rsmpi and CMake must see the same MPI compiler wrapper (a different MPICC rebuilds the crate)
export MPICC="${MPICC:-$(command -v mpicc || true)}"
export MPIEXEC="${MPIEXEC:-$(command -v mpiexec || true)}"
