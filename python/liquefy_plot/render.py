"""Renders the declared figures of a results folder (or of a sweep of them) to PNG files."""

import os
import sys
from pathlib import Path

import matplotlib.pyplot as plt

from .registry import PlotError, figures_for, known_result_types
from .results import read_run


def sweep_members(results_dir):
    """Sub-folders that are runs themselves (a sweep: one per member), in name order."""
    return sorted(p for p in Path(results_dir).iterdir() if (p / "run.json").is_file())


def member_label(member_dir, run):
    """Legend entry of a sweep member: what its overrides set ("csr=0.1, e0=0.7"), else its
    folder name."""
    overrides = run.get("overrides") or []
    parts = []
    for text in overrides:
        key, _, value = str(text).partition("=")
        parts.append(f"{key.rsplit('.', 1)[-1]}={value}")
    return ", ".join(parts) if parts else member_dir.name


def _save(fig, out_dir, name):
    """PNG written under a temporary name and renamed, so a figure is never half there."""
    out_dir.mkdir(parents=True, exist_ok=True)
    final = out_dir / f"{name}.png"
    partial = out_dir / f".{name}.png.partial"
    fig.savefig(partial, format="png", bbox_inches="tight")
    plt.close(fig)
    os.replace(partial, final)
    return final


def overlay(figures, labels):
    """One figure with the lines of every member figure, axis by axis, one colour and one
    legend entry per member. Member figures must share their layout (same function)."""
    first = figures[0]
    combined = plt.figure(figsize=first.get_size_inches())
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for index, template in enumerate(first.axes):
        ax = combined.add_axes(template.get_position())
        ax.set_xlabel(template.get_xlabel())
        ax.set_ylabel(template.get_ylabel())
        ax.set_title(template.get_title())
        ax.set_xscale(template.get_xscale())
        ax.set_yscale(template.get_yscale())
        for member, (fig, label) in enumerate(zip(figures, labels)):
            if index >= len(fig.axes):
                continue
            for n, line in enumerate(fig.axes[index].get_lines()):
                ax.plot(*line.get_data(), color=colours[member % len(colours)],
                        linestyle=line.get_linestyle(), marker=line.get_marker(),
                        label=label if n == 0 else "_nolegend_")
        if ax.get_lines():
            ax.legend()
    for fig in figures:
        plt.close(fig)
    return combined


def render(results_dir, out_dir=None):
    """Renders every figure for ``results_dir``; returns (written paths, failure messages).
    Raises PlotError when nothing declares figures for the folder."""
    results_dir = Path(results_dir)
    if not results_dir.is_dir():
        raise PlotError(f"{results_dir}: not a folder")
    run = read_run(results_dir)
    result_type = run.get("result_type")
    out_dir = Path(out_dir) if out_dir else results_dir / "figures"
    members = sweep_members(results_dir)
    own = figures_for(result_type)

    jobs = []  # (file name, callable producing a matplotlib figure)
    for figure in own or []:
        jobs.append((figure.name, lambda f=figure: f.make(results_dir)))

    member_types = {}
    labels = {}
    for member in members:
        member_run = read_run(member)
        labels[member] = member_label(member, member_run)
        member_types.setdefault(member_run.get("result_type"), []).append(member)
    overlaid = False
    for member_type, paths in member_types.items():
        figures = figures_for(member_type)
        if figures is None:
            continue
        overlaid = True
        for figure in figures:
            name = figure.name if len(member_types) == 1 else f"{member_type}_{figure.name}"
            jobs.append((name, lambda f=figure, p=paths: overlay([f.make(m) for m in p],
                                                              [labels[m] for m in p])))

    if own is None and not overlaid:
        known = ", ".join(known_result_types()) or "none"
        raise PlotError(f"{results_dir}: no figures are declared for result type "
                        f"{result_type!r} (known: {known})")

    written, failures = [], []
    for name, make in jobs:
        try:
            written.append(_save(make(), out_dir, name))
        except PlotError as e:
            failures.append(f"figure {name}: {e}")
        except Exception as e:  # a figure's own bug must not hide the other figures
            failures.append(f"figure {name}: {type(e).__name__}: {e}")
        finally:
            plt.close("all")
    return written, failures


def main(argv=None):
    import argparse

    parser = argparse.ArgumentParser(prog="liquefy plot",
                                     description="Render the figures of a liquefy results folder.")
    parser.add_argument("results_dir", type=Path)
    parser.add_argument("--out", type=Path, default=None,
                        help="folder for the PNG files (default RESULTS_DIR/figures)")
    args = parser.parse_args(argv)
    try:
        written, failures = render(args.results_dir, args.out)
    except PlotError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    for path in written:
        print(path)
    for failure in failures:
        print(f"error: {failure}", file=sys.stderr)
    return 1 if failures else 0
