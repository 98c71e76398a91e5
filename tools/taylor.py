#!/usr/bin/env python3
"""Final shape of a Taylor bar from the runner's last field file (issue 3).

Usage: taylor.py OUTPUT_DIR MATERIAL
Length: the material's volume fraction summed along the axis column (the cells touching the
x = 0 and y = 0 symmetry planes) times the cell heights. Foot diameter: twice the fraction
summed along x in the first cell layer above the wall (z = 0) times the cell widths. The same
measure as tests/solids.rs `taylor`: it counts void inside the bar as missing length. Also
printed: the extent, where the fraction last crosses 0.5 along the same column and row
(linear between cell centres), and the smallest fraction inside the bar (along the axis below
the extent). Needs h5py (pip install h5py numpy).
"""
import glob
import sys

import h5py
import numpy as np

out, material = sys.argv[1], sys.argv[2]
last = sorted(glob.glob(f"{out}/fields_*.h5"))[-1]
with h5py.File(last, "r") as f:
    vf = np.asarray(f[f"cells/volume_fraction/{material}"])  # (z, y, x)
    x = np.asarray(f["mesh/x_nodes"])
    z = np.asarray(f["mesh/z_nodes"])
length = float(np.sum(vf[:, 0, 0] * np.diff(z)))
foot = 2.0 * float(np.sum(vf[0, 0, :] * np.diff(x)))


def extent(f, nodes):
    """Position where f (cell values) last crosses 0.5, from the cell centres."""
    c = 0.5 * (nodes[1:] + nodes[:-1])
    i = max(i for i in range(len(f) - 1) if f[i] >= 0.5 > f[i + 1])
    return c[i] + (f[i] - 0.5) / (f[i] - f[i + 1]) * (c[i + 1] - c[i])


top = extent(vf[:, 0, 0], z)
edge = extent(vf[0, 0, :], x)
inside = float(np.min(vf[:, 0, 0][0.5 * (z[1:] + z[:-1]) < top - (z[1] - z[0])]))
print(
    f"{last}: length {length * 1e3:.2f} mm, foot diameter {foot * 1e3:.2f} mm"
    f" | extent: length {top * 1e3:.2f} mm, foot diameter {2 * edge * 1e3:.2f} mm"
    f" | smallest fraction on the axis inside the bar {inside:.3f}"
)
