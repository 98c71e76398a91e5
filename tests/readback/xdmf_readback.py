"""Reads a cel3d output directory back with independent readers (h5py for the data, the
standard library's XML parser for the XDMF) and checks it against the run (issue 9):

* fields.xmf is a temporal collection with one grid per field file, times increasing and equal
  to each file's `time` attribute, 3DRectMesh topology with node counts (nz+1, ny+1, nx+1);
* every attribute points at an existing dataset of shape (nz, ny, nx), cell-centred, finite;
* the cell fields match the run: the mass from `density` and the node coordinates equals the
  history.csv mass at the same cycle (to 1e-12 relative: the sum is the same cells in another
  order), and the last file's time and cycle are summary.json's.

usage: python xdmf_readback.py OUTPUT_DIR
"""
import csv
import json
import math
import os
import sys
import xml.etree.ElementTree as ET

import h5py
import numpy as np


def main(out):
    root = ET.parse(os.path.join(out, "fields.xmf")).getroot()
    series = root.find("Domain/Grid")
    assert series.get("GridType") == "Collection" and series.get("CollectionType") == "Temporal"
    grids = series.findall("Grid")
    assert grids, "no grids in the series"
    history = {int(r["cycle"]): r for r in csv.DictReader(open(os.path.join(out, "history.csv")))}
    summary = json.load(open(os.path.join(out, "summary.json")))
    last_t = -math.inf
    for g in grids:
        t = float(g.find("Time").get("Value"))
        assert t > last_t, f"times not increasing at {t}"
        last_t = t
        dims = [int(x) for x in g.find("Topology").get("Dimensions").split()]
        assert g.find("Topology").get("TopologyType") == "3DRectMesh"
        items = g.find("Geometry").findall("DataItem")
        fname = items[0].text.split(":")[0]
        with h5py.File(os.path.join(out, fname), "r") as f:
            assert abs(f.attrs["time"] - t) <= 1e-9 * max(abs(t), 1e-30), (f.attrs["time"], t)
            cycle = int(f.attrs["cycle"])
            nodes = [f[item.text.split(":")[1]][()] for item in items]
            assert [len(n) for n in nodes[::-1]] == dims, (dims, [len(n) for n in nodes])
            shape = tuple(d - 1 for d in dims)
            names = []
            for a in g.findall("Attribute"):
                assert a.get("Center") == "Cell"
                path = a.find("DataItem").text.split(":")[1]
                data = f[path][()]
                assert data.shape == shape, (path, data.shape, shape)
                assert np.isfinite(data).all(), path
                names.append(path)
            assert "/cells/density" in names
            dx, dy, dz = (np.diff(n) for n in nodes)
            vol = dz[:, None, None] * dy[None, :, None] * dx[None, None, :]
            mass = float((f["/cells/density"][()] * vol).sum())
            ref = float(history[cycle]["mass_kg"])
            assert abs(mass / ref - 1) < 1e-12, (cycle, mass, ref)
    assert cycle == summary["cycles"] and abs(last_t - summary["time_s"]) <= 1e-9 * summary["time_s"]
    print(f"xdmf read-back: {len(grids)} time steps, {len(names)} cell fields each, shapes, times and mass agree")


if __name__ == "__main__":
    main(sys.argv[1])
