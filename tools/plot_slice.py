#!/usr/bin/env python3
"""Slice of a penetration run's last field file (issue 9): concrete density and HJC damage in
the x-z symmetry plane (y = 0 cells) of a quarter model, with the void the projectile leaves.

Usage: python3 tools/plot_slice.py RUN_DIR OUT.png
  RUN_DIR: a runner output directory (fields.xmf, fields_<cycle>.h5). Needs h5py, matplotlib."""
import os
import sys
import xml.etree.ElementTree as ET

import h5py
import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt


def main(run, out):
    grids = ET.parse(os.path.join(run, "fields.xmf")).getroot().find("Domain/Grid").findall("Grid")
    last = grids[-1]
    fname = last.find("Geometry").findall("DataItem")[0].text.split(":")[0]
    with h5py.File(os.path.join(run, fname), "r") as f:
        x, z = f["/mesh/x_nodes"][()], f["/mesh/z_nodes"][()]
        t = float(f.attrs["time"])
        rho = f["/cells/density"][()][:, 0, :]  # (nz, nx) at the first y cell
        dmg = f["/cells/damage"][()][:, 0, :]
    fig, axes = plt.subplots(1, 2, figsize=(9, 6), sharey=True)
    for ax, data, title, cmap, lim in [
        (axes[0], rho, "density (kg/m$^3$)", "viridis", (0, 2600)),
        (axes[1], dmg, "HJC damage D", "magma", (0, 1)),
    ]:
        m = ax.pcolormesh(x, z, data, cmap=cmap, vmin=lim[0], vmax=lim[1], shading="flat")
        ax.set_title(title)
        ax.set_xlabel("x (m)")
        ax.set_aspect("equal")
        ax.set_xlim(0, min(0.5, x[-1]))
        ax.set_ylim(min(0.0, z[0]) if z[0] > -0.1 else -0.1, min(1.2, z[-1]))
        ax.invert_yaxis()
        fig.colorbar(m, ax=ax, shrink=0.8)
    axes[0].set_ylabel("z (m, depth below the impact face)")
    fig.suptitle(f"{os.path.basename(os.path.normpath(run))}: symmetry plane y = 0 at t = {t * 1e3:.2f} ms")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(f"wrote {out} ({fname}, t = {t:.4e} s)")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
