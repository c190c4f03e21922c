"""One look for every figure: sizes, grid, fonts; helpers that label axes from columns."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)

from .results import axis_label  # noqa: E402

STYLE = {
    "figure.figsize": (6.0, 4.5),
    "figure.dpi": 100,
    "savefig.dpi": 150,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "font.size": 10,
    "legend.fontsize": 8,
    "legend.frameon": False,
    "lines.linewidth": 1.2,
}
plt.rcParams.update(STYLE)


def new_figure(nrows=1, ncols=1, **kwargs):
    """(figure, axes) in the shared style; axes is a single Axes for a 1x1 layout."""
    kwargs.setdefault("figsize", (STYLE["figure.figsize"][0] * ncols,
                                  STYLE["figure.figsize"][1] * nrows))
    kwargs.setdefault("layout", "constrained")
    return plt.subplots(nrows, ncols, **kwargs)


def plot_columns(ax, table, x, y, **kwargs):
    """Plots column y against column x of a Table and labels both axes from the names."""
    line = ax.plot(table[x], table[y], **kwargs)
    ax.set_xlabel(axis_label(x))
    ax.set_ylabel(axis_label(y))
    return line


def plain_log(axis):
    """A log-scaled axis (ax.xaxis or ax.yaxis) read as plain numbers: 1, 2, 5, 10, 20, 50 ...
    at the majors (not 10^0, 2x10^2), unlabelled minors."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    axis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
    axis.set_major_formatter(FuncFormatter(lambda value, _: f"{value:g}"))
    axis.set_minor_formatter(NullFormatter())
