"""Figures for Liquefy results folders (``liquefy plot DIR``).

A results folder holds ``run.json`` (whose ``result_type`` picks the figures) and the CSV
files a command wrote. The figures a result type gets are declared next to it, in
``liquefy_plot/figures/<result_type>.py``::

    from liquefy_plot import Figure, read_csv, new_figure, plot_columns

    def stress_path(results_dir):
        table = read_csv(results_dir / "results.csv")
        fig, ax = new_figure()
        plot_columns(ax, table, "p_kpa", "q_kpa")
        return fig

    FIGURES = [Figure("stress_path", stress_path)]

Extra folders of such files can be put on ``LIQUEFY_FIGURES_PATH`` (``os.pathsep``
separated); they are searched before the package's own ``figures`` folder.
"""

from .registry import Figure, PlotError, figures_for, known_result_types
from .results import Table, axis_label, read_csv, read_run, split_unit
from .style import new_figure, plot_columns

__all__ = [
    "Figure",
    "PlotError",
    "Table",
    "axis_label",
    "figures_for",
    "known_result_types",
    "new_figure",
    "plot_columns",
    "read_csv",
    "read_run",
    "split_unit",
]
