#!/usr/bin/python3
"""The source's DEM measurements of one constant-volume cyclic test run in pieces
(bench/dem/cyclic_runs.sh: OUT/cyclic-muXXX/part-N/dem.csv, half_cycles.csv): the parts are
joined in time order and the shearing rows reported.

  /usr/bin/python3 bench/dem/cyclic_report.py RUN_DIR [--figures DIR] [--json FILE]

Prints (and writes as JSON): cycles sheared, whether and when r_u first reached 0.99
(p <= 0.01 p0), z_IV before loading, at the reversals (|q| = q_amp) and its minimum in the
last cycle, the largest floater ratio f_r^IV, the semifluidized time and strain (p < p_th),
a_c at the reversals, and the anisotropy relation q/(3p) = (2/5)(a_c + a_n + a_t) inside and
outside the semifluidized state (mean absolute difference). With --figures: the stress
path, r_u, z_IV and f_r^IV against N, a_c against N, and the anisotropy relation."""
import argparse
import csv
import json
import math
import sys
from pathlib import Path


def read_rows(path):
    with open(path, newline="") as f:
        return [{k: (float(v) if k != "phase" else v) for k, v in row.items()}
                for row in csv.DictReader(f)]


def csv_of(part, name):
    for candidate in (part / name, part / (name + ".partial")):
        if candidate.exists() and candidate.stat().st_size > 0:
            return candidate
    return None


def joined(run_dir, name):
    parts = sorted((p for p in run_dir.glob("part-*") if p.is_dir()),
                   key=lambda p: int(p.name.split("-")[1]))
    rows, last_time = [], -math.inf
    for part in parts:
        f = csv_of(part, name)
        if f is None:
            continue
        key = "time_s" if name == "dem.csv" else "end_time_s"
        for row in read_rows(f):
            if row[key] > last_time:  # a resumed part repeats nothing after its checkpoint
                rows.append(row)
                last_time = row[key]
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run_dir", type=Path)
    ap.add_argument("--figures", type=Path)
    ap.add_argument("--json", type=Path)
    ap.add_argument("--p-th-kpa", type=float, default=1.0)
    ap.add_argument("--q-amp-kpa", type=float, default=30.0)
    a = ap.parse_args()
    rows = [r for r in joined(a.run_dir, "dem.csv") if r["phase"] in ("2", "3", "shear", "done")]  # Phase::shear, done
    halves = joined(a.run_dir, "half_cycles.csv")
    if not rows:
        sys.exit(f"{a.run_dir}: no shearing rows in part-*/dem.csv")
    p0 = rows[0]["p_kpa"]
    liquefied = next((r for r in rows if r["p_kpa"] <= 0.01 * p0), None)
    reversals = [r for r in rows if abs(r["q_kpa"]) >= 0.98 * a.q_amp_kpa]
    last_cycle = [r for r in rows if r["cycles"] >= rows[-1]["cycles"] - 1.0]
    inside = [r for r in rows if r["p_kpa"] < a.p_th_kpa]
    outside = [r for r in rows if r["p_kpa"] >= a.p_th_kpa]

    def relation(sample):
        if not sample:
            return None
        d = [abs(r["anisotropy_q_over_3p"] - r["q_over_3p"]) for r in sample]
        return {"rows": len(sample), "mean_abs_difference": sum(d) / len(d)}

    # The protocol's own count (completed half-cycles / 2 when r_u first reached 0.99), from
    # the last piece's run.json; the rows' `cycles` column is continuous.
    counted = None
    parts = sorted((p for p in a.run_dir.glob("part-*") if (p / "run.json").exists()),
                   key=lambda p: int(p.name.split("-")[1]))
    if parts:
        summary = json.loads((parts[-1] / "run.json").read_text()).get("summary", {})
        counted = summary.get("cycles_to_liquefaction")
    report = {
        "run": str(a.run_dir.name),
        "rows": len(rows),
        "time_s": rows[-1]["time_s"],
        "cycles": rows[-1]["cycles"],
        "p0_kpa": p0,
        "p_final_kpa": rows[-1]["p_kpa"],
        "r_u_max": max(r["r_u"] for r in rows),
        "liquefied": liquefied is not None,
        "cycles_to_liquefaction": counted if liquefied else None,
        "continuous_cycles_at_liquefaction": liquefied["cycles"] if liquefied else None,
        "z4_before_loading": rows[0]["z_4"],
        "z4_walls_before_loading": rows[0]["z_4_walls"],
        "z4_at_reversals_first_last": [reversals[0]["z_4"], reversals[-1]["z_4"]] if reversals else None,
        "z4_min_last_cycle": min(r["z_4"] for r in last_cycle),
        "floaters4_max": max(r["floaters_4"] for r in rows),
        "semifluid_time_s": sum(h["semifluid_time_s"] for h in halves),
        # Including the current, unfinished half-cycle (half_cycles.csv has finished ones):
        # the time between rows whose mean stress is below p_th.
        "semifluid_time_from_rows_s": sum(b["time_s"] - a_["time_s"] for a_, b in zip(rows, rows[1:])
                                          if a_["p_kpa"] < a.p_th_kpa and b["p_kpa"] < a.p_th_kpa),
        "z4_min": min(r["z_4"] for r in rows),
        "floaters4_at_z4_min": min(rows, key=lambda r: r["z_4"])["floaters_4"],
        "eps_q_min_max": [min(r["eps_q"] for r in rows), max(r["eps_q"] for r in rows)],
        "semifluid_eps_q": sum(h["semifluid_eps_q"] for h in halves),
        "a_c_at_reversals_min_max": [min(r["a_c"] for r in reversals), max(r["a_c"] for r in reversals)] if reversals else None,
        "anisotropy_relation_outside_sf": relation(outside),
        "anisotropy_relation_inside_sf": relation(inside),
    }
    print(json.dumps(report, indent=2))
    if a.json:
        a.json.write_text(json.dumps(report, indent=2) + "\n")
    if a.figures:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        a.figures.mkdir(parents=True, exist_ok=True)
        N = [r["cycles"] for r in rows]  # continuous: half-cycles and the progress of the current one
        col = lambda k: [r[k] for r in rows]
        fig, ax = plt.subplots(2, 3, figsize=(13, 7))
        ax[0, 0].plot(col("p_kpa"), col("q_kpa"), lw=0.6)
        ax[0, 0].set(xlabel="p [kPa]", ylabel="q = σzz − σxx [kPa]", title="stress path")
        ax[0, 1].plot(N, col("r_u"), lw=0.6)
        ax[0, 1].axhline(0.99, color="k", ls=":")
        ax[0, 1].set(xlabel="N", ylabel="r_u")
        ax[0, 2].plot(N, col("z_4"), lw=0.6, label="z_IV")
        ax[0, 2].plot(N, col("z_4_walls"), lw=0.6, label="z_IV with walls")
        ax[0, 2].axhline(4.0, color="k", ls=":")
        ax[0, 2].set(xlabel="N", ylabel="coordination")
        ax[0, 2].legend()
        ax[1, 0].plot(N, col("floaters_4"), lw=0.6)
        ax[1, 0].set(xlabel="N", ylabel="floaters f_r^IV")
        ax[1, 1].plot(N, col("a_c"), lw=0.6)
        ax[1, 1].set(xlabel="N", ylabel="a_c")
        ax[1, 2].plot(col("q_over_3p"), col("anisotropy_q_over_3p"), ".", ms=1)
        lim = max(abs(v) for v in col("q_over_3p")) or 1.0
        ax[1, 2].plot([-lim, lim], [-lim, lim], "k:")
        ax[1, 2].set(xlabel="q/(3p)", ylabel="(2/5)(a_c + a_n + a_t)")
        fig.suptitle(f"{a.run_dir.name}: {rows[-1]['cycles']:.1f} cycles, p = {rows[-1]['p_kpa']:.3g} kPa")
        fig.tight_layout()
        fig.savefig(a.figures / f"dem-{a.run_dir.name}.png", dpi=110)


if __name__ == "__main__":
    main()
