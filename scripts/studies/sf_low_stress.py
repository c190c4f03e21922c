#!/usr/bin/env python3
"""SANISAND-Sf low-stress treatment against the source's x and c_l studies (issue 14).

Runs the Ottawa F-65 DSS of the source (σ'v0 102 kPa, σ'h0 51 kPa, e 0.5836, CSR 0.174, to
the end of the half-cycle in which l reaches 0.6) for the x study (x = 4, 5, 6; c_l = 200),
the c_l study (x = 5; c_l = 100, 200, 300) and the preset's own x = 5.4, c_l = 220, for each
value of one treatment key, one run at a time, and prints/writes a table:
  γ_sf at l = 0.6, N(γ_sf = 6 %), N(l = 0.6), N(γ_SA = 3 %) (the last from a run of the
  preset to γ_SA = 3 %, row preset_3pct).

  /usr/bin/python3 scripts/studies/sf_low_stress.py --liquefy build/release/src/app/liquefy \
      --key integration.low_stress_ratio --values 1e-4,1e-3,1e-2,2e-2 --out runs/sf-low-stress
"""
import argparse
import csv
import json
import os
import subprocess
import sys
from pathlib import Path

CASE = """title = "SANISAND-Sf DSS of the source's sensitivity studies (CSR 0.174, to l = 0.6)"
[material]
preset = "ottawa-f65"
sf = true
[initial]
sigma_v0_kpa = 102
sigma_h0_kpa = 51
void_ratio = 0.5836
[[stage]]
type = "simple_shear"
drainage = "undrained"
strain_increment = {increment}
csr = 0.174
max_cycles = {max_cycles}
max_strain = 0.5
gamma_sf_criteria = [0.06]
stop = {{ l = 0.6, at_half_cycle_end = true }}
[output]
every = 1000
"""

# (label, x, c_l); the source's numbers (x study: γ_sf; c_l study: γ_sf and N(γ_sf = 6 %)).
RUNS = [("x4", 4, 200), ("x5", 5, 200), ("x6", 6, 200), ("cl100", 5, 100), ("cl300", 5, 300),
        ("preset", 5.4, 220), ("preset_3pct", 5.4, 220)]
# preset_3pct runs to γ_SA = 3 % instead of l = 0.6 (N(3 %) of the preset, issue 14's numbers).
EXTRA = {"preset_3pct": ["stage.0.stop={ gamma_sa = 0.03 }", "stage.0.max_cycles=150"]}
SOURCE_GAMMA_SF = {"x4": 0.035, "x5": 0.06, "x6": 0.09, "cl100": 0.06, "cl300": 0.06}
SOURCE_N_SF = {"cl100": 23, "x5": 14, "cl300": 10}


def measure(metrics):
    s = metrics["stages"][0]
    row = {"end": s["end"]}
    stop = s.get("stop_half_cycle")
    g = s.get("gamma_sf_per_half_cycle", [])
    row["gamma_sf_at_l"] = g[stop] if stop is not None and stop < len(g) else float("nan")
    row["n_l"] = (stop + 1) / 2 if stop is not None else float("nan")
    row["n_sf6"] = s.get("cycles_to_gamma_sf", {}).get("6pct", float("nan"))
    n3 = s.get("cycles_to_amplitude", {}).get("3pct")
    row["n_3pct"] = n3 if n3 is not None else float("nan")
    row["min_p_kpa"] = s.get("min_p_kpa", float("nan"))
    return row


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--liquefy", required=True)
    ap.add_argument("--key", default="integration.low_stress_ratio",
                    help="the case key varied; env:NAME varies an environment variable instead")
    ap.add_argument("--values", required=True, help="comma-separated values of --key")
    ap.add_argument("--set", action="append", default=[], help="extra KEY=VALUE for every run")
    ap.add_argument("--increment", default="1e-5")
    ap.add_argument("--max-cycles", default="80")
    ap.add_argument("--runs", default=",".join(r[0] for r in RUNS))
    ap.add_argument("--out", required=True)
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    case = out / "case.toml"
    case.write_text(CASE.format(increment=args.increment, max_cycles=args.max_cycles))
    wanted = args.runs.split(",")
    table = out / "table.csv"
    fields = ["key", "value", "run", "x", "c_l", "gamma_sf_at_l", "n_sf6", "n_l", "n_3pct",
              "min_p_kpa", "end"]
    done = set()
    if table.exists():
        with open(table) as f:
            for r in csv.DictReader(f):
                done.add((r["value"], r["run"]))
    new = not table.exists()
    with open(table, "a", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields)
        if new:
            w.writeheader()
        for value in args.values.split(","):
            for label, x, cl in RUNS:
                if label not in wanted or (value, label) in done:
                    continue
                run_dir = out / f"{args.key}={value}" / label
                env = dict(os.environ)
                cmd = [args.liquefy, "lab", str(case), "-q", "--out", str(run_dir),
                       "--set", f"material.x={x}", "--set", f"material.c_l={cl}"]
                if args.key.startswith("env:"):
                    env[args.key[4:]] = value  # a switch of a research build, not a case key
                else:
                    cmd += ["--set", f"{args.key}={value}"]
                for s in EXTRA.get(label, []) + args.set:
                    cmd += ["--set", s]
                p = subprocess.run(cmd, capture_output=True, text=True, env=env)
                if p.returncode not in (0, 1):
                    print(p.stderr, file=sys.stderr)
                    continue
                row = measure(json.loads((run_dir / "metrics.json").read_text()))
                row.update(key=args.key, value=value, run=label, x=x, c_l=cl)
                w.writerow(row)
                f.flush()
                print(f"{args.key}={value:>8} {label:>6}: γ_sf(l=0.6) = {100*row['gamma_sf_at_l']:5.2f} %"
                      f"  N(γ_sf=6%) = {row['n_sf6']}  N(l=0.6) = {row['n_l']}  N(3%) = {row['n_3pct']}"
                      f"  min p = {row['min_p_kpa']:.3g} kPa", flush=True)


if __name__ == "__main__":
    main()
