#!/usr/bin/env python3
"""Convergence and error-against-cost study (issue 9 pictures; docs/VALIDATION.md tables).

Runs the runner on three problems at several resolutions, measures each run's error against its
reference and its cost (cells, cycles, stepping wall seconds from summary.json), and writes
docs/img/convergence.png (error against cells, with the fitted order) and
docs/img/error_vs_cost.png (error against wall time), plus a Markdown table on stdout.

* Sod shock tube (gas), 50-800 cells: L1 density error against the exact Riemann solution
  (cell averages from the library's own cel_verify_riemann_density, through ctypes).
* Sedov octant (gas), 16^3-64^3: shock radius along the cube diagonal against the exact 1.0
  (half height of the density jump, linear interpolation along the diagonal cells).
* Forrestal 139.3 m/s (HJC concrete, rigid projectile), 32, 22.6 and 16 mm cells: depth of
  penetration against the Forrestal-equation reference 0.156 m (docs/VALIDATION.md).

    python3 tools/convergence.py [--quick] [--out docs/img]

Needs target/release/cel3d and libcel3d.so (cargo build --release), h5py, numpy, matplotlib.
`--quick` runs only the coarse resolutions (a minute).
"""
import argparse
import ctypes
import json
import math
import os
import subprocess
import sys
import tempfile

import h5py
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.path.join(ROOT, "target", "release", "cel3d")
LIB = os.path.join(ROOT, "target", "release", "libcel3d.so")
FORRESTAL_DEPTH = 0.156  # m, Forrestal equation at 139.3 m/s (docs/VALIDATION.md)


def run(scene_text, work, name, extra=()):
    scene = os.path.join(work, name + ".toml")
    out = os.path.join(work, name)
    with open(scene, "w") as f:
        f.write(scene_text)
    subprocess.run([BIN, "run", scene, "--out", out, "--threads", "1", "--quiet", *extra], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    files = sorted(x for x in os.listdir(out) if x.endswith(".h5"))
    return summary, os.path.join(out, files[-1])


def sod(work, n):
    text = open(os.path.join(ROOT, "scenes/verification/sod.toml")).read().replace("cells = 100", f"cells = {n}", 1)
    s, h5 = run(text, work, f"sod{n}")
    rho = h5py.File(h5, "r")["cells/density"][()].reshape(-1)
    lib = ctypes.CDLL(LIB)
    exact = (ctypes.c_double * n)()
    left = (ctypes.c_double * 3)(1.0, 0.0, 1.0)
    right = (ctypes.c_double * 3)(0.125, 0.0, 0.1)
    st = lib.cel_verify_riemann_density(ctypes.c_double(1.4), left, right, ctypes.c_double(0.5),
                                        ctypes.c_double(0.2), ctypes.c_double(0.0), ctypes.c_double(1.0),
                                        ctypes.c_int64(n), exact)
    assert st == 0, st
    err = float(np.mean(np.abs(rho - np.array(exact[:]))))
    return s, err


def sedov(work, n):
    text = open(os.path.join(ROOT, "scenes/verification/sedov.toml")).read().replace("cells = 64", f"cells = {n}")
    s, h5 = run(text, work, f"sedov{n}")
    rho = h5py.File(h5, "r")["cells/density"][()]  # (nz, ny, nx)
    h = 1.2 / n
    diag = np.array([rho[i, i, i] for i in range(n)])
    r = (np.arange(n) + 0.5) * h * math.sqrt(3.0)
    ipk = int(np.argmax(diag))
    half = 0.5 * (diag[ipk] + 1.0)
    radius = float("nan")
    for i in range(ipk, n - 1):
        if diag[i] >= half > diag[i + 1]:
            radius = r[i] + (diag[i] - half) / (diag[i] - diag[i + 1]) * (r[i + 1] - r[i])
            break
    return s, abs(radius - 1.0)


def forrestal(work, cell):
    text = open(os.path.join(ROOT, "scenes/forrestal2003/v139.3.toml")).read()
    s, _ = run(text, work, f"forrestal{cell}", ("--cell", str(cell)))
    depth = s["projectile"]["depth_of_penetration_m"]
    return s, abs(depth - FORRESTAL_DEPTH) / FORRESTAL_DEPTH, depth


def order(ns, errs):
    """Least-squares slope of log(err) against log(1/h) = log(n)."""
    x, y = np.log(np.array(ns, float)), np.log(np.array(errs, float))
    return float(-np.polyfit(x, y, 1)[0]) if len(ns) > 1 else float("nan")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "img"))
    a = ap.parse_args()
    sod_n = [50, 100, 200] if a.quick else [50, 100, 200, 400, 800]
    sedov_n = [16, 24] if a.quick else [16, 24, 32, 48, 64]
    forr_h = [0.032] if a.quick else [0.032, 0.0226, 0.016]
    rows = []
    with tempfile.TemporaryDirectory() as work:
        for n in sod_n:
            s, e = sod(work, n)
            rows.append(("Sod L1 density", n, s["cells"], s["cycles"], s["wall_seconds"], e, ""))
        for n in sedov_n:
            s, e = sedov(work, n)
            rows.append(("Sedov diagonal radius", n, s["cells"], s["cycles"], s["wall_seconds"], e, ""))
        for h in forr_h:
            s, e, d = forrestal(work, h)
            rows.append(("Forrestal 139.3 m/s depth", h, s["cells"], s["cycles"], s["wall_seconds"], e, f"{d:.3f} m"))
    print("| case | resolution | cells | cycles | wall s | error | note |")
    print("|---|---|---|---|---|---|---|")
    for case, res, cells, cyc, wall, e, note in rows:
        print(f"| {case} | {res} | {cells} | {cyc} | {wall:.2f} | {e:.3e} | {note} |")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    cases = []
    for c in dict.fromkeys(r[0] for r in rows):
        sel = [r for r in rows if r[0] == c]
        cases.append((c, sel))
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    for c, sel in cases:
        # the linear cell count per axis: Sod n, Sedov n, Forrestal 1/h
        lin = [r[1] if isinstance(r[1], int) else 1.0 / r[1] for r in sel]
        p = order(lin, [r[5] for r in sel])
        ax.loglog([r[2] for r in sel], [r[5] for r in sel], "o-", label=f"{c} (order {p:.2f} in h)")
    ax.set_xlabel("cells")
    ax.set_ylabel("error (Sod: L1 density; Sedov: |r - 1|; Forrestal: relative depth)")
    ax.set_title("Convergence (tools/convergence.py)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    os.makedirs(a.out, exist_ok=True)
    fig.savefig(os.path.join(a.out, "convergence.png"), dpi=110)
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    for c, sel in cases:
        ax.loglog([max(r[4], 1e-3) for r in sel], [r[5] for r in sel], "o-", label=c)
    ax.set_xlabel("wall seconds of stepping (1 thread)")
    ax.set_ylabel("error")
    ax.set_title("Error against cost (tools/convergence.py)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "error_vs_cost.png"), dpi=110)
    print(f"wrote {a.out}/convergence.png and error_vs_cost.png", file=sys.stderr)


if __name__ == "__main__":
    main()
