"""Figures of one element test (`liquefy lab`), as an engineer reads them: strains in %,
effective stresses primed, every axis with its unit, the case and its key parameters in the
title. Shear tests (simple shear, torsional) are drawn in sigma'_v-tau and gamma-tau,
triaxial tests in p'-q (with the critical-state and dilatancy lines of the material) and
eps_a-q. Drained stages add eps_v-eps_a and e-log p' (with the critical-state line);
undrained stages add r_u-N; SANISAND-Sf runs add gamma_sf-N and gamma_sf-l. A figure that
does not apply to the run (r_u of a drained test) is not drawn: make() returns None."""

import json
import math
from pathlib import Path

import numpy as np

from liquefy_plot.registry import Figure, PlotError
from liquefy_plot.results import read_csv
from liquefy_plot.style import new_figure, plain_log

# One style for every lab axis: effective stresses primed, units in brackets, strains in %.
LABELS = {
    "p_kpa": "$p'$ [kPa]",
    "q_kpa": "$q$ [kPa]",
    "sig_zz_kpa": r"$\sigma'_v$ [kPa]",
    "tau_xz_kpa": r"$\tau_{xz}$ [kPa]",
    "eps_a": r"$\varepsilon_a$ [%]",
    "eps_v": r"$\varepsilon_v$ [%]",
    "gamma_xz": r"$\gamma_{xz}$ [%]",
    "void_ratio": "void ratio $e$",
    "r_u": "$r_u$",
    "cycle": "$N$ [cycles]",
}
STRAINS = {"eps_a", "eps_v", "gamma_xz"}  # fractions in results.csv, percent on the axes
SHEAR_TYPES = ("simple_shear", "torsional")


def _json(path):
    if not path.is_file():
        raise PlotError(f"{path.parent}: {path.name} not found")
    return json.loads(path.read_text())


class Run:
    """One lab results folder: results.csv, metrics.json and run.json's resolved case."""

    def __init__(self, results_dir):
        self.dir = Path(results_dir)
        self.table = read_csv(self.dir / "results.csv")
        self.metrics = _json(self.dir / "metrics.json")
        run_json = self.dir / "run.json"
        self.run = json.loads(run_json.read_text()) if run_json.is_file() else {}
        self.case = self.run.get("case") or {}
        self.stages = self.metrics.get("stages", [])
        material = self.metrics.get("material") or {}
        self.parameters = {k: v.get("value") for k, v in (material.get("parameters") or {}).items()}
        self.model = self.metrics.get("model", "")

    @property
    def shear(self):
        return any(s.get("type") in SHEAR_TYPES for s in self.stages)

    @property
    def drained(self):
        return any(s.get("drainage") == "drained" for s in self.stages)

    @property
    def undrained(self):
        return any(s.get("drainage") == "undrained" for s in self.stages)

    def column(self, name):
        values = np.asarray(self.table[name], dtype=float)
        return values * 100.0 if name in STRAINS else values

    def title(self):
        return self.case.get("title") or self.run.get("case_name") or self.dir.name

    def parameters_line(self):
        """The model and the initial state, plus the cyclic stages' CSR (key parameters)."""
        parts = [self.model] if self.model else []
        e0 = self.column("void_ratio")[0]
        parts.append(f"$e_0$ = {e0:.4g}")
        if self.shear:
            parts.append(rf"$\sigma'_{{v0}}$ = {self.column('sig_zz_kpa')[0]:.4g} kPa")
        else:
            parts.append(f"$p'_0$ = {self.column('p_kpa')[0]:.4g} kPa")
        for stage in self.case.get("stage", []) or []:
            if isinstance(stage, dict) and stage.get("csr") is not None:
                parts.append(f"CSR = {stage['csr']:g}")
        return ", ".join(parts)


def _figure(run, title):
    fig, ax = new_figure()
    ax.set_title(title, fontsize=9)
    fig.suptitle(f"{run.title()}\n{run.parameters_line()}", fontsize=9)
    fig.liquefy_title = run.title()  # what a sweep's overlay keeps
    return fig, ax


def _plot(ax, run, x, y, **kwargs):
    line = ax.plot(run.column(x), run.column(y), **kwargs)
    ax.set_xlabel(LABELS.get(x, x))
    ax.set_ylabel(LABELS.get(y, y))
    return line


def _reference(ax, x, y, label, style):
    """A reference line (material, not data): drawn once in a sweep's overlay."""
    (line,) = ax.plot(x, y, color="0.45", linewidth=0.9, label=label, **style)
    line.set_gid("reference")
    return line


def _stress_lines(run):
    """(label, compression slope, extension slope, p' shift) of the critical-state and
    dilatancy lines in p'-q, from the material parameters metrics.json carries."""
    params = run.parameters
    lines = []
    if "M" in params and "c" in params:  # SANISAND: M_e = c M_c; M^d = M exp(n^d psi) (M15)
        m_c, c = params["M"], params["c"]
        lines.append(("critical state $q = M p'$", m_c, c * m_c, 0.0, {"linestyle": "--"}))
        psi = run.column("psi")
        if "n_d" in params and len(psi) and math.isfinite(psi[0]):
            factor = math.exp(params["n_d"] * psi[0])
            lines.append((rf"dilatancy $M^d = M e^{{n^d \psi_0}}$ at $\psi_0$ = {psi[0]:.3g}",
                          m_c * factor, c * m_c * factor, 0.0, {"linestyle": ":"}))
    elif "friction_deg" in params:  # Mohr-Coulomb: the cone's compression and extension meridians
        s = math.sin(math.radians(params["friction_deg"]))
        cohesion = params.get("cohesion_kpa", 0.0)
        shift = cohesion / math.tan(math.radians(params["friction_deg"])) if s > 0 else 0.0
        lines.append(("failure (Mohr-Coulomb)", 6 * s / (3 - s), 6 * s / (3 + s), shift,
                      {"linestyle": "--"}))
    return lines


def stress_path(results_dir):
    run = Run(results_dir)
    if run.shear:
        fig, ax = _figure(run, "stress path")
        _plot(ax, run, "sig_zz_kpa", "tau_xz_kpa")
        return fig
    fig, ax = _figure(run, "stress path")
    _plot(ax, run, "p_kpa", "q_kpa")
    q = run.column("q_kpa")
    p_max = max(float(np.nanmax(run.column("p_kpa"))), 1e-9) * 1.05
    p = np.array([0.0, p_max])
    for label, compression, extension, shift, style in _stress_lines(run):
        _reference(ax, p, compression * (p + shift), label, style)
        if np.nanmin(q) < 0:  # extension reached: its line too
            _reference(ax, p, -extension * (p + shift), "_nolegend_", style)
    ax.set_xlim(left=0.0)
    if ax.get_legend_handles_labels()[0]:
        ax.legend()
    return fig


def stress_strain(results_dir):
    run = Run(results_dir)
    fig, ax = _figure(run, "stress-strain")
    if run.shear:
        _plot(ax, run, "gamma_xz", "tau_xz_kpa")
    else:
        _plot(ax, run, "eps_a", "q_kpa")
    return fig


def volumetric(results_dir):
    """eps_v-eps_a of drained tests (compression positive: dilation is negative eps_v)."""
    run = Run(results_dir)
    if not run.drained:
        return None
    fig, ax = _figure(run, "volumetric strain (compression positive)")
    _plot(ax, run, "gamma_xz" if run.shear else "eps_a", "eps_v")
    return fig


def e_log_p(results_dir):
    """e-log p' of drained tests, with the critical-state line e_c = e_c0 - lambda_c
    (p'/p_at)^xi (M6) where the material has one."""
    run = Run(results_dir)
    if not run.drained:
        return None
    fig, ax = _figure(run, "void ratio")
    p = run.column("p_kpa")
    _plot(ax, run, "p_kpa", "void_ratio")
    ax.set_xscale("log")
    plain_log(ax.xaxis)
    params = run.parameters
    if all(k in params for k in ("e_c0", "lambda_c", "xi", "p_at_kpa")):
        positive = p[p > 0]
        if len(positive):
            grid = np.geomspace(positive.min() / 1.5, positive.max() * 1.5, 100)
            e_c = params["e_c0"] - params["lambda_c"] * (grid / params["p_at_kpa"]) ** params["xi"]
            _reference(ax, grid, e_c, r"critical state $e_c = e_{c0} - \lambda_c (p'/p_{at})^\xi$",
                       {"linestyle": "--"})
            ax.legend()
    return fig


def ru_n(results_dir):
    run = Run(results_dir)
    if not run.undrained:
        return None
    fig, ax = _figure(run, "excess pore pressure ratio")
    # Within a half-cycle the step count stands in for time: spread each step over its
    # half-cycle so the curve rises continuously instead of in stairs.
    cycle = run.column("cycle") + 0.5 * _half_cycle_fraction(run.column("cycle"))
    ax.plot(cycle, run.column("r_u"))
    ax.set_xlabel(LABELS["cycle"])
    ax.set_ylabel(LABELS["r_u"])
    return fig


def _half_cycle_fraction(cycle):
    fraction = np.zeros_like(cycle)
    start = 0
    for end in range(1, len(cycle) + 1):
        if end == len(cycle) or cycle[end] != cycle[start]:
            n = end - start
            fraction[start:end] = np.arange(n) / max(n, 1)
            start = end
    return fraction


def _per_half_cycle(run, key):
    values, n = [], []
    for stage in run.stages:
        v = stage.get(key, [])
        values.extend(v)
        n.extend((np.arange(len(v)) + 1) * 0.5)
    return np.array(n), np.array(values, dtype=float)


def _has_gamma_sf(run):
    _, gamma_sf = _per_half_cycle(run, "gamma_sf_per_half_cycle")
    return len(gamma_sf) > 0 and bool(np.any(gamma_sf > 0))


def gamma_sf_n(results_dir):
    run = Run(results_dir)
    if not _has_gamma_sf(run):
        return None
    n, gamma_sf = _per_half_cycle(run, "gamma_sf_per_half_cycle")
    fig, ax = _figure(run, "semifluidized shear strain")
    ax.plot(n, gamma_sf * 100.0, marker="o")
    ax.set_xlabel("$N$ [cycles, end of half-cycle]")
    ax.set_ylabel(r"$\gamma_{sf}$ per half-cycle [%]")
    return fig


def gamma_sf_l(results_dir):
    run = Run(results_dir)
    if not _has_gamma_sf(run):
        return None
    _, gamma_sf = _per_half_cycle(run, "gamma_sf_per_half_cycle")
    # l at the end of each half-cycle: the reversal rows, then the last row.
    reversal = run.column("reversal")
    ends = list(np.flatnonzero(reversal > 0.5)) + [len(reversal) - 1]
    l_column = run.column("l")
    l_end = np.array([l_column[i] for i in ends[: len(gamma_sf)]])
    fig, ax = _figure(run, "semifluidized strain vs strain liquefaction factor")
    ax.plot(l_end, gamma_sf[: len(l_end)] * 100.0, marker="o")
    ax.set_xlabel("$l$ at the end of the half-cycle")
    ax.set_ylabel(r"$\gamma_{sf}$ per half-cycle [%]")
    return fig


FIGURES = [
    Figure("stress_path", stress_path),
    Figure("stress_strain", stress_strain),
    Figure("volumetric", volumetric),
    Figure("e_log_p", e_log_p),
    Figure("ru_n", ru_n),
    Figure("gamma_sf_n", gamma_sf_n),
    Figure("gamma_sf_l", gamma_sf_l),
]
