#!/usr/bin/env bash
# Install-and-build test (issue 9): `cmake --install` into a temporary prefix, then build the C
# example (shared and static) and the Fortran example out of tree against it, once with
# find_package(cel3d) and once with plain cc/gfortran and pkg-config; run each.
#   tests/install/run.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$(realpath "$1"); src=$(realpath "$2")
work=$(mktemp -d /tmp/cel3d_install.XXXXXX)
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix
cmake --install "$build" --prefix "$prefix" >/dev/null
echo "installed: $(cd "$prefix" && find . -type f | sort | tr '\n' ' ')"
fortran=ON
[ -f "$prefix/include/cel3d.mod" ] || fortran=OFF

# 1. CMake
cmake -S "$src/tests/install" -B "$work/cmake" -DCMAKE_PREFIX_PATH="$prefix" -DEXAMPLES="$src" \
  -DWITH_FORTRAN=$fortran -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/cmake" -j 2 >/dev/null
"$work/cmake/host_sod_shared" x 100 | tail -1
"$work/cmake/host_sod_static" x 100 | tail -1
if ldd "$work/cmake/host_sod_static" | grep -q libcel3d; then echo "static host links libcel3d.so"; exit 1; fi
[ $fortran = ON ] && (cd "$work" && "$work/cmake/host_sedov_fortran" 16 | tail -1)

# 2. pkg-config with plain compilers
export PKG_CONFIG_PATH="$prefix/lib/pkgconfig"
libdir=$(pkg-config --variable=libdir cel3d)
cc -O2 -Wall -Werror -o "$work/pc_sod" "$src/c-examples/sod.c" $(pkg-config --cflags --libs cel3d) -lm -Wl,-rpath,"$libdir"
"$work/pc_sod" y 100 | tail -1
# static: the archive itself, then the private (native) libraries pkg-config lists for it
cc -O2 -o "$work/pc_sod_static" "$src/c-examples/sod.c" $(pkg-config --cflags cel3d) "$libdir/libcel3d.a" \
  $(pkg-config --static --libs cel3d | sed 's/-lcel3d\b//') -lm
if ldd "$work/pc_sod_static" | grep -q libcel3d; then echo "static pkg-config host links libcel3d.so"; exit 1; fi
"$work/pc_sod_static" z 100 | tail -1
if [ $fortran = ON ]; then
  gfortran -O2 -o "$work/pc_sedov" "$src/fortran-examples/sedov.f90" $(pkg-config --cflags --libs cel3d-fortran) -Wl,-rpath,"$libdir"
  (cd "$work" && "$work/pc_sedov" 16 | tail -1)
fi
echo "install-and-build: CMake and pkg-config hosts (C shared, C static$( [ $fortran = ON ] && echo ', Fortran')) built and passed"
