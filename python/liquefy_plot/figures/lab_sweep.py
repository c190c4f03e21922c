"""Figures of a lab sweep: the CSR-N curve from sweep.csv (cycles to gamma_SA = 3 % and to
initial liquefaction against CSR), one series per value of the other swept keys. Members
that did not reach a criterion are drawn as open markers at their cycle count with an arrow
(not reached within N_max), never as a made-up N. The members' own figures are overlaid by
the renderer with one legend entry per member."""

import csv
import json
from pathlib import Path

import numpy as np

from liquefy_plot.registry import Figure, PlotError
from liquefy_plot.style import new_figure, plain_log

from liquefy_plot.figures.lab import LABELS, STRAINS  # one label style for lab figures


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
    if not any(key.endswith(".csr") for key in rows[0]):
        return None  # no CSR axis: no CSR-N curve (no placeholder figure)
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
    _log_cycles_axis(ax)
    ax.set_xlabel("$N$ [cycles]")
    ax.set_ylabel("CSR")
    ax.set_title(title + " (open: not reached within the run)", fontsize=9)
    ax.legend()
    return fig


def _log_cycles_axis(ax):
    """N on a log axis read as numbers (1, 2, 5, 10, 20, 50 ...), not as powers of ten."""
    ax.set_xscale("log")
    plain_log(ax.xaxis)
    ax.grid(True, which="minor", alpha=0.15)


def csr_n(results_dir):
    return _csr_n(results_dir, "cycles_to_gamma_sa_3pct", r"CSR-N to $\gamma_{SA}$ = 3 %")


def csr_n_liquefaction(results_dir):
    return _csr_n(results_dir, "cycles_to_liquefaction", "CSR-N to initial liquefaction")


def side_by_side(results_dir):
    """Stress path (top) and stress-strain loops (bottom) of each member in its own column,
    on shared axes, so two models on the same test can be compared at a glance."""
    from liquefy_plot.results import read_csv

    rows = _rows(results_dir)
    if len(rows) > 4:
        return None  # side-by-side panels are drawn for up to 4 members
    swept = _axes(rows)
    fig, axes = new_figure(2, len(rows), sharex="row", sharey="row", squeeze=False)
    for column, row in enumerate(rows):
        table = read_csv(Path(results_dir) / row["folder"] / "results.csv")
        metrics = json.loads((Path(results_dir) / row["folder"] / "metrics.json").read_text())
        shear = any(s.get("type") in ("simple_shear", "torsional") for s in metrics["stages"])
        x_path, y_path = ("sig_zz_kpa", "tau_xz_kpa") if shear else ("p_kpa", "q_kpa")
        x_loop, y_loop = ("gamma_xz", "tau_xz_kpa") if shear else ("eps_a", "q_kpa")
        for ax, (x, y) in ((axes[0][column], (x_path, y_path)), (axes[1][column], (x_loop, y_loop))):
            ax.plot(table[x] * (100.0 if x in STRAINS else 1.0), table[y])
            ax.set_xlabel(LABELS[x])
            ax.set_ylabel(LABELS[y])
        label = ", ".join(f"{k} = {row[k]}" for k in swept) or row["folder"]
        axes[0][column].set_title(f"{row['model']}\n{label}")
    return fig


def iso_error_maps(results_dir):
    """One iso-error colour map per member (members of a sweep with an [iso_error] table)."""
    import importlib.util

    from liquefy_plot.results import read_csv

    rows = _rows(results_dir)
    folders = [r for r in rows if (Path(results_dir) / r["folder"] / "iso_error.csv").is_file()]
    if not folders:
        return None  # no member has an iso-error map
    spec = importlib.util.spec_from_file_location(
        "liquefy_plot.figures.lab_iso_error", Path(__file__).with_name("lab_iso_error.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    swept = _axes(rows)
    fig, axes = new_figure(1, len(folders), squeeze=False)
    for ax, row in zip(axes[0], folders):
        module.draw_map(ax, fig, read_csv(Path(results_dir) / row["folder"] / "iso_error.csv"))
        ax.set_title(", ".join(f"{k} = {row[k]}" for k in swept) or row["folder"])
    return fig


FIGURES = [
    Figure("iso_error_maps", iso_error_maps),
    Figure("csr_n", csr_n),
    Figure("csr_n_liquefaction", csr_n_liquefaction),
    Figure("side_by_side", side_by_side),
]
