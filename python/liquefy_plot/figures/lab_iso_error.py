"""Iso-error map of one lab run with an [iso_error] table: the relative stress error delta of
one increment (d_eps_a, d_eps_r) as a colour map (log scale, %), with the 1 % and 5 %
contours."""

from pathlib import Path

import numpy as np
from matplotlib.colors import LogNorm

from liquefy_plot.registry import Figure
from liquefy_plot.results import read_csv
from liquefy_plot.style import new_figure


def draw_map(ax, fig, table):
    """Colour map of one iso_error.csv table on ``ax``."""
    a = np.unique(table["d_eps_a"])
    r = np.unique(table["d_eps_r"])
    grid = np.full((len(a), len(r)), np.nan)
    for da, dr, e in zip(table["d_eps_a"], table["d_eps_r"], table["error_pct"]):
        grid[np.searchsorted(a, da), np.searchsorted(r, dr)] = e
    floor = max(np.nanmin(grid[grid > 0]) if np.any(grid > 0) else 1e-6, 1e-6)
    mesh = ax.pcolormesh(r * 100, a * 100, np.clip(grid, floor, None), shading="nearest",
                         norm=LogNorm(vmin=floor, vmax=max(np.nanmax(grid), 10 * floor)),
                         cmap="viridis")
    if np.nanmax(grid) > 1.0:
        ax.contour(r * 100, a * 100, grid, levels=[1.0, 5.0], colors=["white", "red"],
                   linewidths=1.0)
    fig.colorbar(mesh, ax=ax, label=r"$\delta$ (%)")
    ax.set_xlabel(r"$\Delta\varepsilon_r$ (%)")
    ax.set_ylabel(r"$\Delta\varepsilon_a$ (%)")
    return mesh


def iso_error(results_dir):
    table = read_csv(Path(results_dir) / "iso_error.csv")
    fig, ax = new_figure()
    draw_map(ax, fig, table)
    ax.set_title("iso-error map (contours: 1 %, 5 %)")
    return fig


FIGURES = [Figure("iso_error", iso_error)]
