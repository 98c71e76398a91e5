#!/usr/bin/env python3
"""Residual velocity of the 1500 m/s reinforced-slab shot against concrete strength and against
slab thickness (seed section 5.2.2-5.2.3, its Figs. 17 and 18).

Usage: python3 tools/plot_rc_slab_series.py RUN_ROOT --out-fc docs/img/rc_slab_fc.png \
           --out-thickness docs/img/rc_slab_thickness.png

RUN_ROOT is an output directory of tools/rc_slab.sh holding v1500/ (1.0 m, fc 48 MPa),
v1500-fcF/ (F = 20, 40, 60, 80, 100 MPa) and v1500-tT/ (T = 1.25, 1.5, 1.75 m). A run whose
projectile is still in the slab at the end time is drawn open at its velocity then; one at rest
at zero. The seed gives these two series only as figures and in words (residual velocity falls
slightly with fc and strongly with thickness); its one number for this shot is the 1.0 m,
48 MPa point, about 580 m/s (section 5.2.1 text), drawn as a star.
"""
import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_rc_slab import load  # noqa: E402  (residual velocity and whether the run is over)

SEED_1500 = 580.0


def series(root, names):
    xs, ys, done = [], [], []
    for x, name in names:
        r = load(root, name)
        if r is not None:
            xs.append(x)
            ys.append(r[0])
            done.append(r[1])
    return xs, ys, done


def draw(xs, ys, done, seed_x, xlabel, title, out, label):
    if len(xs) < 2:
        print(out, "not drawn: fewer than two runs of the series")
        return
    fig, ax = plt.subplots(figsize=(5.5, 4))
    ax.plot(xs, ys, "-", color="C0")
    for x, y, d in zip(xs, ys, done):
        ax.plot(x, y, "o", color="C0", mfc="C0" if d else "none")
    ax.plot([], [], "o-", color="C0", label=label)
    ax.plot([seed_x], [SEED_1500], "*", color="k", ms=12, label="seed (Ning et al. 2020), 1.0 m, 48 MPa")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("residual velocity (m/s)")
    ax.set_ylim(bottom=0)
    ax.set_title(title)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(out, list(zip(xs, [round(y, 1) for y in ys])))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("root")
    ap.add_argument("--out-fc", default="docs/img/rc_slab_fc.png")
    ap.add_argument("--out-thickness", default="docs/img/rc_slab_thickness.png")
    ap.add_argument("--label", default="cel3d")
    a = ap.parse_args()
    fc = [(20, "v1500-fc20"), (40, "v1500-fc40"), (48, "v1500"), (60, "v1500-fc60"), (80, "v1500-fc80"),
          (100, "v1500-fc100")]
    draw(*series(a.root, fc), 48, "concrete compressive strength fc (MPa)",
         "1500 m/s, 1.0 m reinforced slab", a.out_fc, a.label)
    th = [(1.0, "v1500"), (1.25, "v1500-t1.25"), (1.5, "v1500-t1.5"), (1.75, "v1500-t1.75")]
    draw(*series(a.root, th), 1.0, "slab thickness (m)", "1500 m/s, 48 MPa reinforced slab",
         a.out_thickness, a.label)


if __name__ == "__main__":
    main()
