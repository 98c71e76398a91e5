#!/usr/bin/env python3
"""Issue 5 acceptance, deceleration: the simulated deceleration at the end of cratering against the
tunnel-phase force of Forrestal's model at the same velocity.

For each run directory (a Forrestal 2003 shot: 13 kg, d = 76.2 mm, CRH 3, 23 MPa concrete of
2040 kg/m^3), reads history.csv, finds the first row where the nose-tip depth reaches the crater
depth 4a (a = d / 2), and compares the filtered deceleration there with
pi a^2 (R + N* rho V^2) / m, V the simulated velocity at that row, for two strengths R: the
Forrestal value S fc (S = 82.6 fc^-0.544 = 15.03, 345.7 MPa) and, optionally, the static
resistance the hjc-23mpa model itself has in the cavity-expansion test (`--model-r`, Pa;
169.7e6, docs/VALIDATION.md). Prints one Markdown row per run.

    python3 tools/deceleration_check.py DIR [DIR ...] [--model-r 169.7e6]
"""
import argparse
import csv
import math
import os

MASS, DIAMETER, PSI, FC, RHO = 13.0, 0.0762, 3.0, 23e6, 2040.0
A = DIAMETER / 2
S = 82.6 * (FC / 1e6) ** -0.544
N_STAR = (8 * PSI - 1) / (24 * PSI ** 2)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dirs", nargs="+")
    ap.add_argument("--model-r", type=float, default=None)
    a = ap.parse_args()
    head = "| run | V0 (m/s) | t at depth 4a (ms) | V there (m/s) | filtered deceleration (g) | Forrestal pi a^2 (S fc + N* rho V^2) / m (g) | error |"
    if a.model_r:
        head += " with the model's R (g) | error |"
    print(head)
    print("|" + "---|" * (head.count("|") - 1))
    for d in a.dirs:
        rows = list(csv.DictReader(open(os.path.join(d, "history.csv"))))
        v0 = float(rows[0]["velocity_z_m_s"])
        hit = next((r for r in rows if float(r["depth_m"]) >= 4 * A), None)
        if hit is None:
            print(f"| {d} | {v0:.1f} | (the tip never reached 4a = {4 * A:.4f} m) |")
            continue
        v = float(hit["velocity_z_m_s"])
        g = 9.80665
        sim = float(hit["deceleration_filtered_m_s2"]) / g
        ref = lambda r: math.pi * A ** 2 * (r + N_STAR * RHO * v * v) / MASS / g
        line = (f"| {'/'.join(os.path.normpath(d).split(os.sep)[-2:])} | {v0:.1f} | {1e3 * float(hit['time_s']):.3f} | {v:.1f} | "
                f"{sim:,.0f} | {ref(S * FC):,.0f} | {100 * (sim / ref(S * FC) - 1):+.0f}% |")
        if a.model_r:
            line += f" {ref(a.model_r):,.0f} | {100 * (sim / ref(a.model_r) - 1):+.0f}% |"
        print(line)


if __name__ == "__main__":
    main()
