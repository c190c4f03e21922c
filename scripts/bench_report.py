#!/usr/bin/env python3
"""Writes docs/performance.md from one `make bench` run (scripts/bench OUT PAGE).

Everything on the page comes from the run's folder: machine.txt (date, machine, load, written
by scripts/bench), the Google Benchmark JSON of every bench_* executable, dem_compare.txt
(bench/dem/run.sh) and flagship.txt. Rows are listed as the benchmarks name them, so the page
follows the benchmarks without edits here; the targets table matches rows by name and says
"no row" when a benchmark it names is gone.
"""
import json
import pathlib
import re
import sys

# (what, benchmark file, row-name regex, counter, unit, scale, target, how the target reads)
TARGETS = [
    ("SANISAND update, reference, drained triaxial (median per increment)", "bench_material",
     r"^DrainedTriaxial_ToyouraDM04_Default$", "median_us", "µs", 1.0, 1.0, "≤"),
    ("SANISAND update, reference, undrained triaxial", "bench_material",
     r"^UndrainedTriaxial_ToyouraDM04_Default$", "median_us", "µs", 1.0, 1.0, "≤"),
    ("SANISAND update, reference, cyclic triaxial", "bench_material",
     r"^CyclicTriaxial_ToyouraDM04_Default$", "median_us", "µs", 1.0, 1.0, "≤"),
    ("SANISAND update, reference, cyclic DSS", "bench_material",
     r"^CyclicDSS_OttawaReference_Default$", "median_us", "µs", 1.0, 1.0, "≤"),
    ("SANISAND-Sf update, undrained triaxial", "bench_material",
     r"^UndrainedTriaxial_ToyouraSf_Default$", "median_us", "µs", 1.0, 1.5, "≤"),
    ("SANISAND-Sf update, cyclic triaxial", "bench_material",
     r"^CyclicTriaxial_ToyouraSf_Default$", "median_us", "µs", 1.0, 1.5, "≤"),
    ("SANISAND-Sf update, cyclic DSS 40 cycles", "bench_material",
     r"^CyclicDSS_OttawaSf_Default$", "median_us", "µs", 1.0, 1.5, "≤"),
    ("continuum, 320 SANISAND-Sf zones, coupled dynamic step, 2 threads", "bench_continuum",
     r"^Step/sanisand_sf/coupled/40/8/2/", "us_per_step", "ms", 1e-3, 0.6, "≤"),
]


def read_keyvalues(path):
    values = {}
    if path.exists():
        for line in path.read_text().splitlines():
            if "=" in line:
                key, value = line.split("=", 1)
                values[key.strip()] = value.strip()
    return values


def load_benchmarks(out):
    runs = {}
    for path in sorted(out.glob("bench_*.json")):
        data = json.loads(path.read_text())
        rows = [b for b in data.get("benchmarks", []) if b.get("run_type", "iteration") == "iteration"]
        runs[path.stem] = rows
    return runs


def number(value, digits=3):
    if value is None:
        return "–"
    if value == 0:
        return "0"
    if abs(value) >= 1e5 or abs(value) < 1e-2:
        return f"{value:.{digits}g}"
    return f"{value:.{digits}g}" if abs(value) < 100 else f"{value:.0f}"


def seconds(row):
    scale = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}[row.get("time_unit", "ns")]
    return row["real_time"] * scale, row["cpu_time"] * scale


def find(runs, file, pattern):
    rx = re.compile(pattern)
    return [row for row in runs.get(file, []) if rx.search(row["name"])]


def targets_table(runs, dem_text, flagship):
    lines = ["| what | measured | target | met |", "|---|---|---|---|"]
    for what, file, pattern, counter, unit, scale, target, relation in TARGETS:
        rows = find(runs, file, pattern)
        if not rows or counter not in rows[0]:
            lines.append(f"| {what} | no row `{pattern}` in {file} | {relation} {target} {unit} | – |")
            continue
        value = rows[0][counter] * scale
        met = value <= target if relation == "≤" else value >= target
        lines.append(f"| {what} (`{rows[0]['name']}`) | {number(value)} {unit} | {relation} {target} {unit} | {'yes' if met else 'no'} |")
    ratio = re.search(r"ratio ours\(2 threads\) / faster peer\(np=2\) = ([0-9.]+)", dem_text or "")
    if ratio:
        value = float(ratio.group(1))
        lines.append(f"| DEM, 4913 jammed spheres, ours on 2 threads / the faster of LAMMPS and LIGGGHTS on 2 workers | {value:.2f} | ≥ 2 | {'yes' if value >= 2 else 'no'} |")
    else:
        lines.append("| DEM against LAMMPS / LIGGGHTS | not measured (bench/dem/run.sh wrote no ratio) | ≥ 2 | – |")
    bare = find(runs, "bench_lab", r"^BM_BareMaterialUpdate$")
    driver = find(runs, "bench_lab", r"^BM_DriverDss$")
    if bare and driver:
        overhead = driver[0]["cpu_time"] / bare[0]["cpu_time"] - 1.0
        lines.append(f"| lab driver over the bare material update, DSS (CPU time) | {100 * overhead:+.1f} % | ≤ 20 % | {'yes' if overhead <= 0.2 else 'no'} |")
    if flagship is not None:
        lines.append(f"| flagship simulations (`make run` without the figures), wall | {flagship:.1f} s | ≤ 10 s | {'yes' if flagship <= 10 else 'no'} |")
    else:
        lines.append("| flagship simulations (`make run` without the figures), wall | not measured in this run | ≤ 10 s | – |")
    return lines


def material_table(rows):
    lines = ["| row | sub-increments per increment | mean µs | median µs | p90 µs |", "|---|---|---|---|---|"]
    for row in rows:
        lines.append("| `{}` | {} | {} | {} | {} |".format(
            row["name"], number(row.get("substeps_per_increment")), number(row.get("us_per_increment")),
            number(row.get("median_us")), number(row.get("p90_us"))))
    return lines


def continuum_table(rows):
    lines = ["| row (`Step/<material>/<dry or coupled>/<zones wide>/<zones high>/<threads>`) | zones | µs per step | µs per zone-step |",
             "|---|---|---|---|"]
    for row in rows:
        lines.append("| `{}` | {} | {} | {} |".format(
            row["name"].replace("/real_time", ""), number(row.get("zones")), number(row.get("us_per_step")),
            number(row.get("us_per_zone_step"))))
    return lines


def dem_table(rows):
    lines = ["| row | particles | particle-steps/s | contacts per particle | solid fraction |", "|---|---|---|---|---|"]
    for row in rows:
        lines.append("| `{}` | {} | {} | {} | {} |".format(
            row["name"].replace("/real_time", ""), number(row.get("particles")), number(row.get("particle_steps_per_s")),
            number(row.get("contacts_per_particle")), number(row.get("solid_fraction"), 4)))
    return lines


def generic_table(rows):
    lines = ["| row | wall time | CPU time |", "|---|---|---|"]
    for row in rows:
        wall, cpu = seconds(row)
        lines.append(f"| `{row['name']}` | {number(wall * 1e3)} ms | {number(cpu * 1e3)} ms |")
    return lines


def load_note(machine):
    """A warning when the run shared the cores with other work (load above the core count)."""
    try:
        load = float(machine.get("load_before", "").split()[0])
        cores = int(machine.get("cores", ""))
    except (ValueError, IndexError):
        return []
    if load <= cores:
        return []
    return [f"**Loaded machine:** the 1-minute load average was {load:g} on {cores} cores when the run",
            "started. Wall times then include waiting for a core (worst for the 2-thread rows, whose",
            "threads wait for each other); medians and CPU times are less affected.", ""]


def leap_rows(out):
    """Rows of bench/continuum/run.sh's leap_timing.csv (full-size LEAP-UCD-2017 runs)."""
    path = out / "leap_timing.csv"
    if not path.exists():
        return []
    import csv
    return list(csv.DictReader(path.open()))


def leap_section(rows):
    """The full LEAP runs as timed, and each model's wall from the study's log."""
    if not rows:
        return []
    lines = [
        "## Full LEAP-UCD-2017 run (`bench/continuum/run.sh`)",
        "",
        "`examples/continuum/07-leap-ucd-2017.toml` at full size (static stages, 16 s of shaking,",
        "10 s of dissipation). `study`: both models from one command, side by side; its notes give",
        "each model's own wall. CPU: user + system of the whole command.",
        "",
        "| run | binary | threads | wall s | CPU s | exit | notes |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(f"| {r['run']} | {r['binary']} | {r['threads']} | {r['wall_s']} | "
                     f"{r.get('cpu_s', '')} | {r['exit_code']} | {r.get('notes', '')} |")
    return lines + [""]


def leap_target(rows):
    """Target row: the slowest model's wall in the current build's study, ≤ 60 s."""
    for r in rows:
        if r["run"] == "study" and r["binary"].startswith("current"):
            walls = [float(kv.split("=")[1]) for kv in r.get("notes", "").split() if "=" in kv]
            if walls:
                worst = max(walls)
                return [f"| full LEAP run, wall per model in the study (slowest model) | {worst:.1f} s | ≤ 60 s | {'yes' if worst <= 60 else 'no'} |"]
    return ["| full LEAP run, wall per model | not measured in this run | ≤ 60 s | – |"]


def main():
    out = pathlib.Path(sys.argv[1])
    page = pathlib.Path(sys.argv[2])
    machine = read_keyvalues(out / "machine.txt")
    runs = load_benchmarks(out)
    dem_text = (out / "dem_compare.txt").read_text() if (out / "dem_compare.txt").exists() else None
    flagship_values = read_keyvalues(out / "flagship.txt")
    flagship = float(flagship_values["flagship_s"]) if "flagship_s" in flagship_values else None

    text = [
        "# Performance",
        "",
        "<!-- Generated by `make bench` (scripts/bench, scripts/bench_report.py) from one run; do not",
        "     edit by hand: rerun `make bench` and commit the page. -->",
        "",
        "Measured speeds of every benchmark in `bench/` and of the flagship, all from one run of",
        "`make bench`, which rewrites this page. Compare rows within the page only: the machine is",
        "shared, and a load average above the core count means the run had company.",
        "",
        "| | |",
        "|---|---|",
        f"| date (UTC) | {machine.get('date_utc', '?')} |",
        f"| machine | {machine.get('cpu', '?')}, {machine.get('cores', '?')} cores, {machine.get('memory', '?')} |",
        f"| system | {machine.get('os', '?')}, Linux {machine.get('kernel', '?')} |",
        f"| compiler, build | {machine.get('compiler', '?')}, {machine.get('build_type', '?')} |",
        f"| commit | {machine.get('commit', '?')} |",
        f"| load average (1, 5, 15 min) before / after | {machine.get('load_before', '?')} / {machine.get('load_after', '?')} |",
        f"| OMP_WAIT_POLICY | {machine.get('omp_wait_policy', '?')} |",
        "",
        *load_note(machine),
        "## Targets",
        "",
        *targets_table(runs, dem_text, flagship),
        *leap_target(leap_rows(out)),
        "",
    ]
    if "bench_material" in runs:
        text += [
            "## Material update (`bench_material`)",
            "",
            "Each row replays a workload's recorded history of 1e-5 strain increments through",
            "`update`, one call per increment; the row's suffix names the integration options",
            "(`_Default` = `IntegrationOptions{}`). Mean: CPU time of the replay over the",
            "increments; median and p90: of the per-increment wall time in a second, clocked pass.",
            "Workloads: drained and undrained triaxial, Toyoura DM04 or Sf, `e0` 0.833, `p0` 100 kPa,",
            "to 25 %; cyclic triaxial, `p0` 293 kPa, `e0` 0.808, `q` amplitude 114.2 kPa, to `ε_a` 5 %;",
            "cyclic DSS, Ottawa F-65 reference or Sf, `σ'_v0` 102 kPa, CSR 0.174, 40 cycles or `γ` 10 %.",
            "",
            *material_table(runs["bench_material"]),
            "",
        ]
    if "bench_continuum" in runs:
        text += [
            "## Continuum step (`bench_continuum`)",
            "",
            "One explicit step of a layered column, dry or coupled (pore fluid), per material.",
            "",
            *continuum_table(runs["bench_continuum"]),
            "",
        ]
    text += leap_section(leap_rows(out))
    if "bench_dem" in runs or dem_text:
        text += ["## DEM (`bench_dem`, `bench/dem/compare.sh`)", ""]
        if "bench_dem" in runs:
            text += [*dem_table(runs["bench_dem"]), ""]
        if dem_text:
            text += ["Ours against LAMMPS and LIGGGHTS on the same jammed packing, back to back:", "", "```text",
                     *[line for line in dem_text.splitlines() if line.strip()], "```", ""]
    if "bench_lab" in runs:
        text += [
            "## Element lab driver (`bench_lab`)",
            "",
            "The Ottawa F-65 Sf DSS at CSR 0.174 (Δγ = 1e-5, 3 cycles): the bare material update",
            "against the lab's `run_test`, without and with building every results row.",
            "",
            *generic_table(runs["bench_lab"]),
            "",
        ]
    for name, rows in runs.items():
        if name in ("bench_material", "bench_continuum", "bench_dem", "bench_lab"):
            continue
        text += [f"## `{name}`", "", *generic_table(rows), ""]
    # Timed executables that are not Google Benchmark: their console output as printed.
    for path in sorted(out.glob("bench_*.txt")):
        if path.stem in runs:
            continue
        lines = [line for line in path.read_text().splitlines() if line.strip()]
        if lines:
            text += [f"## `{path.stem}`", "", "```text", *lines, "```", ""]
    if flagship is not None:
        text += [
            "## Flagship",
            "",
            f"`make run`'s simulations (examples/lab/08 and the 10-member CSR–N sweep of examples/lab/07,",
            f"sweep members on all cores): {flagship:.1f} s wall. Rendering the figures is not included.",
            "",
        ]
    text += [
        "## Reproduce",
        "",
        "```sh",
        "make bench        # builds build/release, runs everything above, rewrites this page",
        "```",
        "",
        "One benchmark alone, e.g. the material update with the default options:",
        "",
        "```sh",
        "build/release/bench/material/bench_material --benchmark_filter='_Default$' --benchmark_counters_tabular=true",
        "```",
        "",
        "`bash scripts/bench BUILD` runs against another build; `LIQUEFY_BENCH_PAGE=` (empty) skips the",
        "page, `LIQUEFY_BENCH_OUT=DIR` sets the folder of the raw results (JSON, console output).",
        "",
    ]
    page.write_text("\n".join(text))


if __name__ == "__main__":
    main()
