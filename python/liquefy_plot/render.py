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
    legend entry per member. Member figures must share their layout (same function); a
    member whose figure does not apply (None) is left out, and None is returned when none
    applies. Reference lines (gid "reference": a material's critical-state line) keep their
    own style and are drawn once per label. The title is the members' case title
    (``fig.liquefy_title``) when they set one."""
    pairs = [(fig, label) for fig, label in zip(figures, labels) if fig is not None]
    if not pairs:
        return None
    first = pairs[0][0]
    combined = plt.figure(figsize=first.get_size_inches())
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    title = getattr(first, "liquefy_title", None)
    if title:
        combined.suptitle(title, fontsize=9)
    for index, template in enumerate(first.axes):
        ax = combined.add_axes(template.get_position())
        ax.set_xlabel(template.get_xlabel())
        ax.set_ylabel(template.get_ylabel())
        ax.set_title(template.get_title(), fontsize=9)
        ax.set_xscale(template.get_xscale())
        ax.set_yscale(template.get_yscale())
        references = set()
        for member, (fig, label) in enumerate(pairs):
            if index >= len(fig.axes):
                continue
            data_lines = 0
            for line in fig.axes[index].get_lines():
                if line.get_gid() == "reference":
                    # Once per label; unlabelled ones (an extension branch) once per member.
                    key = line.get_label()
                    if key in references:
                        continue
                    if not key.startswith("_"):
                        references.add(key)
                    ax.plot(*line.get_data(), color=line.get_color(),
                            linestyle=line.get_linestyle(), linewidth=line.get_linewidth(),
                            label=key, gid="reference")
                    continue
                ax.plot(*line.get_data(), color=colours[member % len(colours)],
                        linestyle=line.get_linestyle(), marker=line.get_marker(),
                        label=label if data_lines == 0 else "_nolegend_")
                data_lines += 1
        if ax.get_lines():
            ax.legend()
    for fig, _ in pairs:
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
            fig = make()
            if fig is None:  # the figure does not apply to this run (r_u of a drained test)
                continue
            written.append(_save(fig, out_dir, name))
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
