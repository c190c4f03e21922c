#!/usr/bin/env python3
"""Figure of the SANISAND-Sf low-stress study from the table.csv of sf_low_stress.py.

  /usr/bin/python3 scripts/studies/sf_low_stress_plot.py runs/sf-low-stress/table.csv \
      docs/figures/sf-low-stress-sensitivity.png
"""
import csv
import math
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

P_AT_KPA = 101.3


def number(text):
    try:
        v = float(text)
        return v if math.isfinite(v) else None
    except (TypeError, ValueError):
        return None


def main():
    table, out = sys.argv[1], sys.argv[2]
    rows = defaultdict(dict)  # run -> value -> row
    with open(table) as f:
        for r in csv.DictReader(f):
            rows[r["run"]][float(r["value"])] = r
    fig, axes = plt.subplots(1, 3, figsize=(13.5, 4.2))

    def series(run, column):
        xs, ys = [], []
        for value in sorted(rows[run]):
            y = number(rows[run][value][column])
            if y is not None:
                xs.append(value * P_AT_KPA)
                ys.append(y)
        return xs, ys

    ax = axes[0]
    xs, ys = series("preset_3pct", "n_3pct")
    ax.plot(xs, ys, "o-", color="k", label="preset (x 5.4, c_l 220)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("p_min = ε_m p_at (kPa)")
    ax.set_ylabel("N(γ_SA = 3 %)")
    ax.set_title("cycles to 3 % at CSR 0.174")
    ax.legend(fontsize=8)

    ax = axes[1]
    for run, source, color in [("x4", 3.5, "tab:blue"), ("x5", 6, "tab:orange"), ("x6", 9, "tab:green")]:
        xs, ys = series(run, "gamma_sf_at_l")
        ax.plot(xs, [100 * y for y in ys], "o-", color=color, label=f"{run[0]} = {run[1:]} (c_l 200)")
        ax.axhspan(0.75 * source, 1.25 * source, color=color, alpha=0.12)
        ax.axhline(source, color=color, ls="--", lw=0.8)
    ax.set_xscale("log")
    ax.set_xlabel("p_min = ε_m p_at (kPa)")
    ax.set_ylabel("γ_sf of the half-cycle where l reaches 0.6 (%)")
    ax.set_title("x study (dashed: source ± 25 %)")
    ax.legend(fontsize=8)

    ax = axes[2]
    for run, source, color in [("cl100", 23, "tab:blue"), ("x5", 14, "tab:orange"), ("cl300", 10, "tab:green")]:
        cl = 200 if run == "x5" else int(run[2:])
        xs, ys = series(run, "n_sf6")
        ax.plot(xs, ys, "o-", color=color, label=f"c_l = {cl}: N(γ_sf = 6 %)")
        xs, ys = series(run, "n_l")
        ax.plot(xs, ys, "s:", color=color, ms=4, label=f"c_l = {cl}: N(l = 0.6)")
        ax.axhspan(0.75 * source, 1.25 * source, color=color, alpha=0.12)
        ax.axhline(source, color=color, ls="--", lw=0.8)
    ax.set_xscale("log")
    ax.set_xlabel("p_min = ε_m p_at (kPa)")
    ax.set_ylabel("cycles")
    ax.set_title("c_l study, x = 5 (dashed: source ± 25 %)")
    ax.legend(fontsize=7, ncol=1)
    fig.tight_layout()
    fig.savefig(out, dpi=110)


if __name__ == "__main__":
    main()
