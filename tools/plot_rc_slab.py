#!/usr/bin/env python3
"""Residual velocity against striking velocity, reinforced and plain slab (seed section 5).

Usage: python3 tools/plot_rc_slab.py RUN_ROOT [RUN_ROOT ...] --out docs/img/rc_slab_residual.png
       python3 tools/plot_rc_slab.py --table docs/data/rc_slab_residual.csv \
           --out docs/img/rc_slab_residual_10mm.png

With --table the points come from a CSV of measured results (columns cell_m, rebar (0/1),
striking_m_s, residual_m_s, exited (0/1): the rows of docs/VALIDATION.md), so the figure can be
redrawn without the run directories (hundreds of MB each at 10 mm).

Each RUN_ROOT is an output directory of tools/rc_slab.sh (e.g. output/rc-slab/h0.02) holding
vV/ and plain-vV/ runs. A run whose projectile has not left the slab is drawn with an open
marker at its velocity at the end time; one that came to rest inside it at zero. The seed's values (Ning et al. 2020, section 5.2 text:
with rebar 450 -> 580 m/s, without 550 -> 700 m/s over 1200 -> 1500 m/s) are drawn as lines
between the two end points the text gives (the intermediate points are read off its Fig. 16
only approximately, so they are not drawn).
"""
import argparse
import csv
import json
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

VELOCITIES = [1200, 1300, 1400, 1500]


def load(root, name):
    try:
        d = json.load(open(os.path.join(root, name, "summary.json")))
    except OSError:
        return None
    p = d["projectile"]
    if p.get("residual_velocity_m_s") is not None:
        return p["residual_velocity_m_s"], True
    if p["status"] == "stopped":
        # no perforation: the residual velocity is zero
        return 0.0, True
    v = p["velocity_m_s"]
    return sum(x * x for x in v) ** 0.5, False


def draw(ax, pts, marker, colour, label):
    """One series of (striking, residual, done) points: a line, filled markers for finished
    runs, open ones for runs still in the slab, and a legend entry."""
    ax.plot([p[0] for p in pts], [p[1] for p in pts], "-", color=colour, lw=0.8)
    for v, y, done in pts:
        ax.plot(v, y, marker, color=colour, mfc=colour if done else "none")
    ax.plot([], [], marker + "-", color=colour, label=f"cel3d {label}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("roots", nargs="*")
    ap.add_argument("--table", help="CSV of measured points instead of run directories")
    ap.add_argument("--out", default="docs/img/rc_slab_residual.png")
    a = ap.parse_args()
    if not a.roots and not a.table:
        ap.error("give RUN_ROOT directories or --table")
    fig, ax = plt.subplots(figsize=(8.6, 4.4))
    ax.plot([1200, 1500], [450, 580], "k-", lw=1, label="seed, with rebar (3 mm cells)")
    ax.plot([1200, 1500], [550, 700], "k--", lw=1, label="seed, without rebar")
    markers = "osd^v"
    for r, root in enumerate(a.roots):
        cell = os.path.basename(os.path.normpath(root)).lstrip("h")
        for prefix, colour, label in [("v", "C0", "with rebar"), ("plain-v", "C1", "without rebar")]:
            pts = [(v, load(root, f"{prefix}{v}")) for v in VELOCITIES]
            pts = [(v, x) for v, x in pts if x is not None]
            if not pts:
                continue
            draw(ax, [(v, y, done) for v, (y, done) in pts], markers[r % 5], colour, f"{label}, {cell} m cells")
    if a.table:
        rows = [r for r in csv.DictReader(open(a.table))]
        cells = sorted({r["cell_m"] for r in rows}, key=float)
        for r, cell in enumerate(cells):
            for rebar, colour, label in [("1", "C0", "with rebar"), ("0", "C1", "without rebar")]:
                pts = sorted(
                    (float(x["striking_m_s"]), float(x["residual_m_s"]), x["exited"] == "1")
                    for x in rows
                    if x["cell_m"] == cell and x["rebar"] == rebar
                )
                if pts:
                    draw(ax, pts, markers[r % 5], colour, f"{label}, {cell} m cells")
    ax.plot([], [], "o", color="grey", mfc="none", label="open: still in the slab at the end time")
    ax.set_xlabel("striking velocity (m/s)")
    ax.set_ylabel("residual velocity (m/s)")
    ax.set_title("9.7 kg CRH-1.2 ogive through a 1.0 m 48 MPa slab")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)
    print("wrote", a.out)


if __name__ == "__main__":
    main()
