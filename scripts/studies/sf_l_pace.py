#!/usr/bin/env python3
"""Why l grows more slowly with the low-stress cut-off: the factors of its rate, measured.

The rate of the strain liquefaction factor (docs/material.md (M25)) is
    dl = <L> p_cyc c_l <1 - p_r> (1 - l)^n_l,   p_cyc = (p_in / p_inr)^a,   p_r = p / p_th
(c_r = 0 here). For the source's DSS (Ottawa F-65 preset, x = 5, c_l = 200, CSR 0.174,
sigma'v0 = 102 kPa, sigma'h0 = 51 kPa, e = 0.5836, to the end of the half-cycle in which l
reaches 0.6) this runs the lab test once per cut-off eps_m (every step in memory), takes p_in
of each half-cycle as p at the reversal that starts it (checked against the material's own
p_in, liquefy.Material.drive, over the first half-cycles), and splits each half-cycle's growth
of l into
    dl_half = c_l * sum over steps of  p_cyc * <1 - p_r> * (1 - l)^n_l * <L>,
reporting per half-cycle: p_in (kPa), p_cyc, the <L>-weighted mean of <1 - p_r>, the plastic
loading below p_th (sum of <L>, i.e. dl / (c_l p_cyc <1 - p_r> (1 - l)^n_l)) and dl.
It writes one CSV row per (eps_m, half-cycle) and prints a summary over the half-cycles in
which l goes from 0.05 to 0.6.

    PYTHONPATH=python /usr/bin/python3 scripts/studies/sf_l_pace.py --out runs/sf-l-pace
"""
import argparse
import csv
import os

import numpy as np

import liquefy

P_TH = 10.0  # kPa, the preset's
P_INR = 25.0  # kPa
A = 8.0
C_L = 200.0
N_L = 8.0


def case(eps_m):
    return {
        "material": {"preset": "ottawa-f65", "sf": True, "x": 5.0, "c_l": C_L},
        "integration": {"low_stress_ratio": eps_m},
        "initial": {"sigma_v0_kpa": 102.0, "sigma_h0_kpa": 51.0, "void_ratio": 0.5836},
        "stage": [{"type": "simple_shear", "drainage": "undrained", "strain_increment": 1e-5,
                   "csr": 0.174, "max_cycles": 80, "max_strain": 0.5,
                   "stop": {"l": 0.6, "at_half_cycle_end": True}}],
    }


def analyse(eps_m):
    run = liquefy.lab(case(eps_m))
    gamma = np.asarray(run["gamma_xz"])
    l = np.asarray(run["l"])
    p = np.asarray(run["p_kpa"])
    reversal = np.asarray(run["reversal"])
    # p_in is p at the lab's reversal row: the model's loading reversal follows it within a few
    # steps and sets p_in to the p at the start of that sub-increment. Checked on the first
    # 2000 steps by replaying the strain increments through the same material (a replay of
    # the whole run drifts apart at round-off once p meets the cut-off, which is not smooth).
    material = liquefy.Material("sanisand", preset="ottawa-f65", sf=True, x=5.0, c_l=C_L,
                                integration={"low_stress_ratio": eps_m})
    state = material.initial_state(sigma=[51, 51, 102, 0, 0, 0], void_ratio=0.5836)
    increments = np.zeros((2000, 6))
    increments[:, 5] = np.diff(gamma[:2001])
    replay = material.drive(increments, state, variables=["p_kpa", "p_in_kpa"])
    reversals = np.nonzero(reversal)[0]
    p_in_check = 0.0
    for r in reversals[reversals < 1990]:
        p_in_check = max(p_in_check, abs(replay["p_in_kpa"][r + 4] - p[r]))
    rows = []
    bounds = [0] + [int(r) for r in reversals] + [len(l) - 1]
    for half, (first, last) in enumerate(zip(bounds[:-1], bounds[1:])):
        p_in = p[first] if half > 0 else p[0]
        p_cyc = (p_in / P_INR) ** A
        if last <= first:
            continue
        dl_half = loading = weighted = gamma_sf = 0.0
        for i in range(first + 1, last + 1):
            if p[i] < P_TH:
                gamma_sf += abs(gamma[i] - gamma[i - 1])
            dl = l[i] - l[i - 1]
            # The step's factors: p_r at the step's mean p, (1 - l)^n_l at its mean l.
            one_minus = max(1.0 - 0.5 * (p[i] + p[i - 1]) / P_TH, 0.0)
            base = C_L * p_cyc * (1.0 - 0.5 * (l[i] + l[i - 1])) ** N_L
            if dl <= 0 or one_minus <= 0 or base <= 0:
                continue
            lam = dl / (base * one_minus)
            dl_half += dl
            loading += lam
            weighted += lam * one_minus
        rows.append({"eps_m": eps_m, "half_cycle": half, "l_start": l[first], "l_end": l[last],
                     "dl": dl_half, "p_in_kpa": p_in, "p_cyc": p_cyc,
                     "mean_one_minus_p_r": weighted / loading if loading else float("nan"),
                     "plastic_loading_below_p_th": loading, "gamma_sf": gamma_sf,
                     "min_p_kpa": float(np.min(p[first:last + 1]))})
    return rows, p_in_check, run.metrics["stages"][0]["half_cycles"]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--values", default="1e-4,2e-2", help="eps_m values, comma separated")
    parser.add_argument("--out", required=True)
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    table = []
    for text in args.values.split(","):
        eps_m = float(text)
        rows, error, halves = analyse(eps_m)
        table += rows
        grow = [r for r in rows if r["l_start"] >= 0.05 and r["l_start"] < 0.6]
        print(f"eps_m = {eps_m:g}: {halves} half-cycles (N(l = 0.6) = {halves / 2:g}), "
              f"p_in check {error:.1e} kPa; over the {len(grow)} half-cycles from l = 0.05 "
              f"to 0.6: mean p_in {np.mean([r['p_in_kpa'] for r in grow]):.2f} kPa, "
              f"mean p_cyc {np.mean([r['p_cyc'] for r in grow]):.3g}, "
              f"mean <1 - p_r> {np.mean([r['mean_one_minus_p_r'] for r in grow]):.3f}, "
              f"mean plastic loading below p_th {np.mean([r['plastic_loading_below_p_th'] for r in grow]):.3g}, "
              f"mean gamma_sf {np.mean([r['gamma_sf'] for r in grow]):.4f}, "
              f"mean dl {np.mean([r['dl'] for r in grow]):.4f}")
    with open(os.path.join(args.out, "l_pace.csv"), "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(table[0].keys()))
        writer.writeheader()
        writer.writerows(table)


if __name__ == "__main__":
    main()
