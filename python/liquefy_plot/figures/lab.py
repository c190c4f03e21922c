"""Figures of one element test (`liquefy lab`): stress path, stress-strain loops, r_u-N,
gamma_sf-N and gamma_sf-l. Shear tests (simple shear, torsional) are drawn in sigma'_v-tau
and gamma-tau, triaxial tests in p-q and eps_a-q."""

import json
from pathlib import Path

import numpy as np

from liquefy_plot.registry import Figure, PlotError
from liquefy_plot.results import read_csv
from liquefy_plot.style import new_figure, plot_columns


def _metrics(results_dir):
    path = Path(results_dir) / "metrics.json"
    if not path.is_file():
        raise PlotError(f"{results_dir}: metrics.json not found")
    return json.loads(path.read_text())


def _is_shear(results_dir):
    stages = _metrics(results_dir).get("stages", [])
    return any(s.get("type") in ("simple_shear", "torsional") for s in stages)


def stress_path(results_dir):
    table = read_csv(Path(results_dir) / "results.csv")
    fig, ax = new_figure()
    if _is_shear(results_dir):
        plot_columns(ax, table, "sig_zz_kpa", "tau_xz_kpa")
        ax.set_title("stress path (vertical effective stress vs shear stress)")
    else:
        plot_columns(ax, table, "p_kpa", "q_kpa")
        ax.set_title("stress path")
    return fig


def stress_strain(results_dir):
    table = read_csv(Path(results_dir) / "results.csv")
    fig, ax = new_figure()
    if _is_shear(results_dir):
        plot_columns(ax, table, "gamma_xz", "tau_xz_kpa")
    else:
        plot_columns(ax, table, "eps_a", "q_kpa")
    ax.set_title("stress-strain loops")
    return fig


def ru_n(results_dir):
    table = read_csv(Path(results_dir) / "results.csv")
    fig, ax = new_figure()
    # Within a half-cycle the step count stands in for time: spread each step over its
    # half-cycle so the curve rises continuously instead of in stairs.
    cycle = table["cycle"] + 0.5 * _half_cycle_fraction(table)
    ax.plot(cycle, table["r_u"])
    ax.set_xlabel("N (cycles)")
    ax.set_ylabel("$r_u$")
    ax.set_title("excess pore pressure ratio")
    return fig


def _half_cycle_fraction(table):
    cycle = table["cycle"]
    fraction = np.zeros_like(cycle)
    start = 0
    for end in range(1, len(cycle) + 1):
        if end == len(cycle) or cycle[end] != cycle[start]:
            n = end - start
            fraction[start:end] = np.arange(n) / max(n, 1)
            start = end
    return fraction


def _per_half_cycle(results_dir, key):
    values, n = [], []
    for stage in _metrics(results_dir).get("stages", []):
        v = stage.get(key, [])
        values.extend(v)
        n.extend((np.arange(len(v)) + 1) * 0.5)
    return np.array(n), np.array(values)


def gamma_sf_n(results_dir):
    n, gamma_sf = _per_half_cycle(results_dir, "gamma_sf_per_half_cycle")
    fig, ax = new_figure()
    ax.plot(n, gamma_sf * 100.0, marker="o")
    ax.set_xlabel("N (cycles, end of half-cycle)")
    ax.set_ylabel(r"$\gamma_{sf}$ per half-cycle (%)")
    ax.set_title("semifluidized shear strain")
    return fig


def gamma_sf_l(results_dir):
    table = read_csv(Path(results_dir) / "results.csv")
    _, gamma_sf = _per_half_cycle(results_dir, "gamma_sf_per_half_cycle")
    # l at the end of each half-cycle: the reversal rows, then the last row.
    ends = list(np.flatnonzero(table["reversal"] > 0.5)) + [len(table) - 1]
    l_end = np.array([table["l"][i] for i in ends[: len(gamma_sf)]])
    fig, ax = new_figure()
    ax.plot(l_end, gamma_sf[: len(l_end)] * 100.0, marker="o")
    ax.set_xlabel("$l$ at the end of the half-cycle")
    ax.set_ylabel(r"$\gamma_{sf}$ per half-cycle (%)")
    ax.set_title("semifluidized strain vs strain liquefaction factor")
    return fig


FIGURES = [
    Figure("stress_path", stress_path),
    Figure("stress_strain", stress_strain),
    Figure("ru_n", ru_n),
    Figure("gamma_sf_n", gamma_sf_n),
    Figure("gamma_sf_l", gamma_sf_l),
]
