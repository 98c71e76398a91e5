#!/usr/bin/env python3
"""Issue 5, speed against error: Forrestal depth of penetration at several cell sizes.

Runs `cel3d run scenes/forrestal2003/vV.toml --cell H --threads 1` for each striking velocity
and cell size (two runs side by side by default, one per core), then prints a Markdown table
(depth, Forrestal-equation reference and error, cells, cycles, stepping wall seconds, energy
balance) and, per velocity, the observed convergence order and the Richardson-extrapolated depth
from the three finest sizes, and writes a plot of depth against cell size and against wall
time (docs/img/forrestal_convergence.png).

    python3 tools/forrestal_convergence.py [--cells 0.016,0.011,0.008] [--velocities 200.0,378.6]
        [--out output/forrestal_convergence] [--parallel 2] [--reuse] [--plot docs/img/...png]

`--reuse` keeps runs whose summary.json is already there (a long study can be resumed).
Needs target/release/cel3d (cargo build --release) and matplotlib for the plot.

Order and extrapolation: with d(h) = d_inf + C h^p through the three finest points
(h1 > h2 > h3), p solves (d2 - d3) / (d1 - d2) = (h2^p - h3^p) / (h1^p - h2^p) (bisection on
0.05 <= p <= 8; no root means the increments do not shrink monotonically and no order is
reported), then C = (d2 - d3) / (h2^p - h3^p) and d_inf = d3 - C h3^p.
"""
import argparse
import json
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.path.join(ROOT, "target", "release", "cel3d")
# Forrestal equation (S = 82.6 fc^-0.544, N* from CRH 3, crater 4a), docs/VALIDATION.md table
REFERENCE = {"139.3": 0.156, "200.0": 0.240, "250.0": 0.330, "283.7": 0.401, "336.6": 0.529, "378.6": 0.643}
# the same equation with the static resistance the hjc-23mpa model itself has in the
# cavity-expansion test (R = 169.7 MPa instead of S fc): what the model alone implies
MODEL = {"139.3": 0.238, "200.0": 0.404, "250.0": 0.582, "283.7": 0.720, "336.6": 0.966, "378.6": 1.182}


def run(v, h, out, reuse):
    d = os.path.join(out, f"h{h}", f"v{v}")
    summary = os.path.join(d, "summary.json")
    if not (reuse and os.path.exists(summary)):
        os.makedirs(d, exist_ok=True)
        with open(d + ".log", "w") as log:
            subprocess.run([BIN, "run", os.path.join(ROOT, f"scenes/forrestal2003/v{v}.toml"), "--cell", str(h),
                            "--threads", "1", "--out", d, "--quiet"], check=True, stdout=log, stderr=log)
    with open(summary) as f:
        return json.load(f)


def order(hs, ds):
    """Observed order and extrapolated depth from the three finest (h descending)."""
    (h1, h2, h3), (d1, d2, d3) = hs[-3:], ds[-3:]
    if (d1 - d2) == 0 or (d2 - d3) / (d1 - d2) <= 0:
        return None, None
    ratio = (d2 - d3) / (d1 - d2)
    f = lambda p: (h2 ** p - h3 ** p) / (h1 ** p - h2 ** p) - ratio
    lo, hi = 0.05, 8.0
    if f(lo) * f(hi) > 0:
        return None, None
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if f(lo) * f(mid) <= 0:
            hi = mid
        else:
            lo = mid
    p = 0.5 * (lo + hi)
    c = (d2 - d3) / (h2 ** p - h3 ** p)
    return p, d3 - c * h3 ** p


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cells", default="0.016,0.011,0.008")
    ap.add_argument("--velocities", default="200.0,378.6")
    ap.add_argument("--out", default=os.path.join(ROOT, "output", "forrestal_convergence"))
    ap.add_argument("--parallel", type=int, default=2)
    ap.add_argument("--reuse", action="store_true")
    ap.add_argument("--plot", default=os.path.join(ROOT, "docs", "img", "forrestal_convergence.png"))
    a = ap.parse_args()
    cells = sorted((float(x) for x in a.cells.split(",")), reverse=True)
    vels = a.velocities.split(",")
    jobs = [(v, h) for h in cells for v in vels]
    with ThreadPoolExecutor(a.parallel) as pool:
        results = dict(zip(jobs, pool.map(lambda j: run(j[0], j[1], a.out, a.reuse), jobs)))
    print("| V0 (m/s) | cell (m) | depth (m) | Forrestal eq. (m) | error | model-implied (m) | error | cells | cycles | "
          "wall (s) | energy balance |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    series = {}
    for v in vels:
        for h in cells:
            s = results[(v, h)]
            d = s["projectile"]["depth_of_penetration_m"]
            ref = REFERENCE.get(v)
            err = f"{100 * (d / ref - 1):+.1f}%" if ref else "-"
            mod = MODEL.get(v)
            err_mod = f"{100 * (d / mod - 1):+.1f}%" if mod else "-"
            print(f"| {v} | {h} | {d:.4f} | {ref} | {err} | {mod} | {err_mod} | {s['cells']} | {s['cycles']} | "
                  f"{s['wall_seconds']:.0f} | "
                  f"{100 * s['energy_relative_error']:+.3f}% |")
            series.setdefault(v, []).append((h, d, s["wall_seconds"]))
    for v, pts in series.items():
        hs, ds = [p[0] for p in pts], [p[1] for p in pts]
        if len(pts) >= 3:
            p, d_inf = order(hs, ds)
            if p is None:
                print(f"{v} m/s: increments {[round(ds[i + 1] - ds[i], 4) for i in range(len(ds) - 1)]} m do not "
                      "shrink monotonically: no observed order")
            else:
                ref = REFERENCE.get(v)
                tail = f" ({100 * (d_inf / ref - 1):+.1f}% from the Forrestal equation" if ref else " ("
                tail += f", {100 * (d_inf / MODEL[v] - 1):+.1f}% from the model-implied depth)" if v in MODEL else ")"
                print(f"{v} m/s: observed order {p:.2f}, Richardson-extrapolated depth {d_inf:.4f} m{tail}")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        import matplotlib.ticker
    except ImportError:
        print("matplotlib not found: no plot", file=sys.stderr)
        return
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
    for v, pts in series.items():
        hs, ds, ws = zip(*pts)
        line, = ax1.plot([1e3 * h for h in hs], ds, "o-", label=f"{v} m/s")
        ax2.plot(ws, ds, "o-", color=line.get_color(), label=f"{v} m/s")
        for ax in (ax1, ax2):
            if v in REFERENCE:
                ax.axhline(REFERENCE[v], color=line.get_color(), ls=":", lw=1)
            if v in MODEL:
                ax.axhline(MODEL[v], color=line.get_color(), ls="--", lw=1)
    ax1.set_xlabel("cell size along the path (mm)")
    ax1.invert_xaxis()
    ax2.set_xscale("log")
    ax2.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax2.set_xlabel("stepping wall time, one thread (s)")
    for ax in (ax1, ax2):
        ax.set_ylabel("depth of penetration (m)")
        ax.grid(alpha=0.3)
        ax.legend(title="dotted: Forrestal equation\ndashed: the model's own R", fontsize=8, title_fontsize=8)
    fig.suptitle("Forrestal 2003 shots, hjc-23mpa, quarter model: depth against resolution and cost")
    fig.tight_layout()
    fig.savefig(a.plot, dpi=110)
    print(f"plot: {a.plot}")


if __name__ == "__main__":
    main()
