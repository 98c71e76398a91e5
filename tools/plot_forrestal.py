#!/usr/bin/env python3
"""Plots for docs/VALIDATION.md (issue 5): depth of penetration against striking velocity, with
the Forrestal-equation reference (S = 82.6 fc^-0.544) and the depths the target model implies
(the same equation with the cavity-expansion resistance R of `cel3d cavity-expansion`), and the
filtered deceleration histories against the Forrestal tunnel force.

Usage: python3 tools/plot_forrestal.py RUN_DIR R_PA [OUT_DIR [LABEL]]
  RUN_DIR holds v139.3/ ... v378.6/ (summary.json, history.csv) as tools/forrestal.sh writes them;
  R_PA: the model's static resistance in Pa (169.7e6 for hjc-23mpa, docs/VALIDATION.md);
  LABEL: the legend of the simulated points (default "cel3d (16 mm cells, quarter model)").
Needs matplotlib (pip install matplotlib)."""
import csv, json, math, os, sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

M, A, PSI, RHO, FC = 13.0, 0.0381, 3.0, 2040.0, 23.0e6
N = (8 * PSI - 1) / (24 * PSI * PSI)
S = 82.6 * (FC / 1e6) ** -0.544
VELOCITIES = [139.3, 200.0, 250.0, 283.7, 336.6, 378.6]


def forrestal(r, vs):
    v1 = (M * vs * vs - 4 * math.pi * A ** 3 * r) / (M + 4 * math.pi * A ** 3 * N * RHO)
    if v1 <= 0:
        return math.sqrt(M * vs * vs / (math.pi * A * A * r / (4 * A)))
    return M / (2 * math.pi * A * A * RHO * N) * math.log(1 + N * RHO * v1 / r) + 4 * A


def main():
    run, r_model = sys.argv[1], float(sys.argv[2])
    out = sys.argv[3] if len(sys.argv) > 3 else "docs/img"
    label = sys.argv[4] if len(sys.argv) > 4 else "cel3d (16 mm cells, quarter model)"
    os.makedirs(out, exist_ok=True)
    vs = [120 + 2 * i for i in range(140)]
    sim = []
    for v in VELOCITIES:
        p = os.path.join(run, f"v{v}", "summary.json")
        if os.path.exists(p):
            sim.append((v, json.load(open(p))["projectile"]["depth_of_penetration_m"]))
    fig, ax = plt.subplots(figsize=(6, 4.2))
    ax.plot(vs, [forrestal(S * FC, v) for v in vs], "k-", label=f"Forrestal equation, S = {S:.1f} (reference)")
    ax.plot(vs, [forrestal(r_model, v) for v in vs], "k--", label=f"Forrestal equation with the model's R = {r_model / FC:.2f} fc")
    ax.plot([v for v, _ in sim], [d for _, d in sim], "ro", label=label)
    ax.set_xlabel("striking velocity (m/s)")
    ax.set_ylabel("depth of penetration (m)")
    ax.set_title("13 kg CRH-3 ogive into hjc-23mpa (Forrestal 2003 / seed section 4)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "forrestal_depth.png"), dpi=120)
    fig, ax = plt.subplots(figsize=(6, 4.2))
    for v in VELOCITIES:
        p = os.path.join(run, f"v{v}", "history.csv")
        if not os.path.exists(p):
            continue
        rows = list(csv.DictReader(open(p)))
        t = [1e3 * float(r["time_s"]) for r in rows]
        g = [float(r["deceleration_filtered_g"]) for r in rows]
        ax.plot(t, g, lw=1, label=f"{v} m/s")
    tunnel = math.pi * A * A * (S * FC + N * RHO * 378.6 ** 2) / M / 9.80665
    ax.axhline(tunnel, color="k", ls=":", lw=1, label="Forrestal tunnel force at 378.6 m/s")
    ax.axhline(math.pi * A * A * r_model / M / 9.80665, color="k", ls="--", lw=1, label="model's static resistance")
    ax.set_xlabel("time (ms)")
    ax.set_ylabel("filtered deceleration (g)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "forrestal_deceleration.png"), dpi=120)
    print("wrote", os.path.join(out, "forrestal_depth.png"), os.path.join(out, "forrestal_deceleration.png"))


if __name__ == "__main__":
    main()
