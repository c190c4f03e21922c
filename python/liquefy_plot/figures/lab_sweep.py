"""Figures of a lab sweep: the CSR-N curve from sweep.csv (cycles to gamma_SA = 3 % and to
initial liquefaction against CSR), one series per value of the other swept keys. Members
that did not reach a criterion are drawn as open markers at their cycle count with an arrow
(not reached within N_max), never as a made-up N. The members' own figures are overlaid by
the renderer with one legend entry per member."""

import csv
from pathlib import Path

import numpy as np

from liquefy_plot.registry import Figure, PlotError
from liquefy_plot.style import new_figure


def _rows(results_dir):
    path = Path(results_dir) / "sweep.csv"
    if not path.is_file():
        raise PlotError(f"{results_dir}: sweep.csv not found")
    with path.open(newline="") as handle:
        return list(csv.DictReader(handle))


def _csr_key(rows):
    for key in rows[0]:
        if key.endswith(".csr"):
            return key
    raise PlotError("the sweep has no stage.N.csr axis: no CSR-N curve")


def _axes(rows):
    """The swept keys: the columns between "model" and the per-stage metrics."""
    keys = list(rows[0])
    swept = []
    for key in keys[keys.index("model") + 1:]:
        if key.startswith("stage.") and not key.endswith(".csr"):
            break
        swept.append(key)
    return swept


def _csr_n(results_dir, criterion, title):
    rows = _rows(results_dir)
    csr_key = _csr_key(rows)
    stage = csr_key.split(".")[1]
    others = [k for k in _axes(rows) if k != csr_key and not k.startswith("stage.")]
    series = {}
    for row in rows:
        label = ", ".join(f"{k} = {row[k]}" for k in others) or row.get("model", "")
        series.setdefault(label, []).append(row)
    fig, ax = new_figure()
    for label, members in series.items():
        csr = np.array([float(r[csr_key]) for r in members])
        n = np.array([float(r[f"stage.{stage}.{criterion}"]) if r[f"stage.{stage}.{criterion}"]
                      else np.nan for r in members])
        order = np.argsort(csr)
        (line,) = ax.plot(n[order], csr[order], marker="o", label=label)
        missing = np.isnan(n)
        if missing.any():
            reached = np.array([float(r[f"stage.{stage}.half_cycles"] or 0) / 2 for r in members])
            ax.plot(reached[missing], csr[missing], marker=">", linestyle="none",
                    markerfacecolor="none", color=line.get_color(),
                    label="_nolegend_")
    ax.set_xscale("log")
    ax.set_xlabel("N (cycles)")
    ax.set_ylabel("CSR")
    ax.set_title(title + " (open: not reached within the run)")
    ax.legend()
    return fig


def csr_n(results_dir):
    return _csr_n(results_dir, "cycles_to_gamma_sa_3pct", r"CSR-N to $\gamma_{SA}$ = 3 %")


def csr_n_liquefaction(results_dir):
    return _csr_n(results_dir, "cycles_to_liquefaction", "CSR-N to initial liquefaction")


FIGURES = [Figure("csr_n", csr_n), Figure("csr_n_liquefaction", csr_n_liquefaction)]
