"""Figures of a calibration (`liquefy calibrate`): each target against the model at the start
and at the optimum (one panel per target: the members over the swept value with the targets'
tolerance bands, or a curve target's data with the model curves), the objective over the
evaluations with the best so far, and the path of each parameter."""

import json
import math
from pathlib import Path

import numpy as np

from liquefy_plot.registry import Figure, PlotError
from liquefy_plot.results import axis_label, read_csv
from liquefy_plot.style import new_figure


def _report(results_dir):
    path = Path(results_dir) / "calibration.json"
    if not path.is_file():
        raise PlotError(f"{results_dir}: calibration.json not found")
    report = json.loads(path.read_text())
    if report.get("cancelled"):
        raise PlotError(f"{results_dir}: the calibration was interrupted (rerun it to resume)")
    return report


def _value(entry):
    return math.nan if entry is None else float(entry)


def _panels(count):
    columns = min(count, 3)
    rows = (count + columns - 1) // columns
    fig, axes = new_figure(rows, columns, squeeze=False)
    flat = list(axes.flat)
    for ax in flat[count:]:
        ax.axis("off")
    return fig, flat[:count]


def _metric_panel(ax, target):
    members = target["members"]
    xs = [_value(m["sweep_value"]) for m in members]
    if any(math.isnan(x) for x in xs):
        xs = list(range(len(members)))
        ax.set_xticks(xs, [m["label"] or "run" for m in members], rotation=20, fontsize=7)
    else:
        ax.set_xlabel(target["sweep_key"])
    goal = np.array([_value(m["target"]) for m in members])
    tolerance = np.array([_value(m["tolerance"]) for m in members])
    start = np.array([_value(m["start"]["used"]) for m in members])
    best = np.array([_value(m["best"]["used"]) for m in members])
    ax.errorbar(xs, goal, yerr=tolerance, fmt="s", color="black", capsize=3,
                label="target ± tolerance")
    ax.plot(xs, start, "o--", mfc="none", color="tab:gray", label="start")
    ax.plot(xs, best, "o-", color="tab:blue", label="fitted")
    for x, m, y in zip(xs, members, best):
        if not m["best"]["reached"]:
            ax.annotate("not reached", (x, y), fontsize=7, color="tab:red")
    level = target.get("level")
    ax.set_ylabel(target["metric"] + (f" ({level:g})" if level is not None else ""))
    ax.set_title(target["name"], fontsize=9)
    ax.legend()


def _curve_panel(ax, results_dir, index, target):
    folder = Path(results_dir)
    data = read_csv(folder / f"curve_{index}_data.csv")
    x, y = data.names[0], data.names[1]
    ax.plot(data[x], data[y], "s", ms=3, color="black", label="data")
    for name, style in (("start", dict(ls="--", color="tab:gray")),
                        ("best", dict(color="tab:blue"))):
        file = folder / f"curve_{index}_{name}.csv"
        if file.is_file():
            model = read_csv(file)
            if len(model):
                ax.plot(model[x], model[y], label="fitted" if name == "best" else name, **style)
    ax.set_xlabel(axis_label(x))
    ax.set_ylabel(axis_label(y))
    ax.set_title(target["name"], fontsize=9)
    ax.legend()


def targets(results_dir):
    report = _report(results_dir)
    fig, axes = _panels(len(report["targets"]))
    for index, (ax, target) in enumerate(zip(axes, report["targets"])):
        if target["metric"] == "curve":
            _curve_panel(ax, results_dir, index, target)
        else:
            _metric_panel(ax, target)
    return fig


def objective_history(results_dir):
    log = read_csv(Path(results_dir) / "evaluations.csv")
    evaluation = log["evaluation"]
    objective = log["objective"]
    phase = log["phase"]
    fig, ax = new_figure()
    search = phase == 0
    ax.semilogy(evaluation[search], objective[search], "o", ms=3, color="tab:gray",
                label="evaluation")
    best = np.minimum.accumulate(np.where(search, objective, np.inf))
    ax.semilogy(evaluation[search], best[search], "-", color="tab:blue", label="best so far")
    if np.any(~search):
        ax.semilogy(evaluation[~search], objective[~search], "x", color="tab:orange",
                    label="sensitivity runs")
    ax.set_xlabel("evaluation")
    ax.set_ylabel("objective")
    ax.legend()
    return fig


def parameters(results_dir):
    report = _report(results_dir)
    log = read_csv(Path(results_dir) / "evaluations.csv")
    keys = [p["key"] for p in report["parameters"]]
    fig, axes = _panels(len(keys))
    for ax, parameter in zip(axes, report["parameters"]):
        values = log[parameter["key"]]
        ax.plot(log["evaluation"], values, "o-", ms=3)
        ax.axhline(parameter["best"], color="tab:blue", lw=0.8, ls=":")
        ax.set_ylim(parameter["min"], parameter["max"])
        if parameter["log"]:
            ax.set_yscale("log")
        ax.set_xlabel("evaluation")
        ax.set_ylabel(parameter["key"])
    return fig


FIGURES = [Figure("targets", targets), Figure("objective_history", objective_history),
           Figure("parameters", parameters)]
