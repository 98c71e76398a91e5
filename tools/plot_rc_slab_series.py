#!/usr/bin/env python3
"""Residual velocity of the 1500 m/s reinforced-slab shot against concrete strength and against
slab thickness (seed section 5.2.2-5.2.3, its Figs. 17 and 18).

Usage: python3 tools/plot_rc_slab_series.py RUN_ROOT [--fc-root DIR] --out-fc docs/img/rc_slab_fc.png \
           --out-thickness docs/img/rc_slab_thickness.png [--label TEXT]
       python3 tools/plot_rc_slab_series.py --table docs/data/rc_slab_series.csv \
           --out-fc docs/img/rc_slab_fc.png --out-thickness docs/img/rc_slab_thickness.png

RUN_ROOT is an output directory of tools/rc_slab.sh holding v1500/ (1.0 m, fc 48 MPa),
v1500-fcF/ (F = 20, 40, 60, 80, 100 MPa; or under --fc-root) and v1500-tT/ (T = 1.25, 1.5,
1.75 m). With --table the points come from a CSV of measured results instead (columns series
(fc or thickness), label, x (MPa or m), residual_m_s, final (1: the projectile left the slab or
came to rest; 0: still moving at the end time, drawn open at its speed then)): the rows of
docs/VALIDATION.md, so the figures need no run directories. A run whose projectile is still in
the slab at the end time is drawn open at its velocity then; one at rest at zero. The seed gives
these two series only as figures and in words (residual velocity falls slightly with fc and
strongly with thickness); its one number for this shot is the 1.0 m, 48 MPa point, about
580 m/s (section 5.2.1 text), drawn as a star. The dashed line is the Forrestal penetration
equation's tunnel force (the equation of the Forrestal tables in docs/VALIDATION.md:
S = 82.6 fc^-0.544, fc in MPa, N* = (8 psi - 1) / (24 psi^2)) integrated over the slab thickness from 1500 m/s, as for a
semi-infinite target (no entrance crater, no rear-face scabbing): an independent trend, not
the seed's curve.
"""
import argparse
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_rc_slab import load  # noqa: E402  (residual velocity and whether the run is over)

SEED_1500 = 580.0
# the seed's section 5 shot: 9.7 kg, d = 100 mm, CRH 1.2, 1500 m/s; hjc-48mpa density
MASS, RADIUS, CRH, V0, RHO = 9.7, 0.05, 1.2, 1500.0, 2440.0


def forrestal_residual(fc_mpa, thickness_m):
    """Speed (m/s) after `thickness_m` of tunnel with F = pi a^2 (S fc + N* rho V^2):
    m V dV/dx = -F gives V^2(x) = (V0^2 + R / (N* rho)) exp(-2 pi a^2 N* rho x / m) - R / (N* rho)."""
    n_star = (8.0 * CRH - 1.0) / (24.0 * CRH**2)
    r = 82.6 * fc_mpa**-0.544 * fc_mpa * 1e6
    k = 2.0 * math.pi * RADIUS**2 * n_star * RHO / MASS
    v2 = (V0**2 + r / (n_star * RHO)) * math.exp(-k * thickness_m) - r / (n_star * RHO)
    return math.sqrt(max(v2, 0.0))


def series(root, names):
    xs, ys, done = [], [], []
    for x, name in names:
        r = load(root, name)
        if r is not None:
            xs.append(x)
            ys.append(r[0])
            done.append(r[1])
    return xs, ys, done


def draw(curves, seed_x, xlabel, title, out, reference):
    """curves: list of (label, xs, ys, final) drawn on one axis with the seed's point and the
    Forrestal-equation reference (xs, ys)."""
    curves = [c for c in curves if len(c[1]) >= 2]
    if not curves:
        print(out, "not drawn: fewer than two runs of the series")
        return
    fig, ax = plt.subplots(figsize=(6.2, 4.2))
    for n, (label, xs, ys, done) in enumerate(curves):
        colour = f"C{n}"
        ax.plot(xs, ys, "-", color=colour)
        for x, y, d in zip(xs, ys, done):
            ax.plot(x, y, "o", color=colour, mfc=colour if d else "none")
        ax.plot([], [], "o-", color=colour, label=label)
        print(out, label, list(zip(xs, [round(y, 1) for y in ys])))
    ax.plot([seed_x], [SEED_1500], "*", color="k", ms=12, label="seed (Ning et al. 2020), 1.0 m, 48 MPa")
    ax.plot(*reference, "k--", lw=1, label="Forrestal equation, semi-infinite target (no crater, no rear face)")
    ax.plot([], [], "o", color="grey", mfc="none", label="open: still in the slab at the end time")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("residual velocity (m/s)")
    ax.set_ylim(bottom=0)
    ax.set_title(title)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out, dpi=120)


def from_table(path, series_name):
    """The curves of one series (fc or thickness) of a CSV table, in the order of first label."""
    rows = [r for r in csv.DictReader(open(path)) if r["series"] == series_name]
    labels = list(dict.fromkeys(r["label"] for r in rows))
    curves = []
    for label in labels:
        pts = sorted((float(r["x"]), float(r["residual_m_s"]), r["final"] == "1") for r in rows if r["label"] == label)
        curves.append((label, [p[0] for p in pts], [p[1] for p in pts], [p[2] for p in pts]))
    return curves


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("root", nargs="?")
    ap.add_argument("--fc-root", help="where the v1500-fcF runs are (default: RUN_ROOT)")
    ap.add_argument("--table", help="CSV of measured points instead of run directories")
    ap.add_argument("--out-fc", default="docs/img/rc_slab_fc.png")
    ap.add_argument("--out-thickness", default="docs/img/rc_slab_thickness.png")
    ap.add_argument("--label", default="cel3d")
    a = ap.parse_args()
    if (a.root is None) == (a.table is None):
        ap.error("give RUN_ROOT or --table")
    fc_title, th_title = "1500 m/s, 1.0 m reinforced slab", "1500 m/s, 48 MPa reinforced slab"
    fc_label, th_label = "concrete compressive strength fc (MPa)", "slab thickness (m)"
    fcs = [20 + i for i in range(81)]
    fc_ref = (fcs, [forrestal_residual(f, 1.0) for f in fcs])
    ths = [1.0 + 0.01 * i for i in range(76)]
    th_ref = (ths, [forrestal_residual(48.0, t) for t in ths])
    if a.table:
        draw(from_table(a.table, "fc"), 48, fc_label, fc_title, a.out_fc, fc_ref)
        draw(from_table(a.table, "thickness"), 1.0, th_label, th_title, a.out_thickness, th_ref)
        return
    fc_root = a.fc_root or a.root
    xs, ys, done = series(fc_root, [(f, f"v1500-fc{f}") for f in (20, 40, 60, 80, 100)])
    base = series(a.root, [(48, "v1500")])
    pts = sorted(zip(xs + base[0], ys + base[1], done + base[2]))
    draw([(a.label, [p[0] for p in pts], [p[1] for p in pts], [p[2] for p in pts])], 48, fc_label, fc_title, a.out_fc, fc_ref)
    th = [(1.0, "v1500"), (1.25, "v1500-t1.25"), (1.5, "v1500-t1.5"), (1.75, "v1500-t1.75")]
    draw([(a.label, *series(a.root, th))], 1.0, th_label, th_title, a.out_thickness, th_ref)


if __name__ == "__main__":
    main()
