"""Figures of a continuum run (`liquefy continuum`): time histories of the node recorders
(horizontal acceleration, excess pore pressure, horizontal displacement), zone recorders
(p, tau_xz, l) and the 5 %-damped response spectra. Columns are `<recorder>.<quantity>` in
history.csv (see docs/continuum.md)."""

from pathlib import Path

import numpy as np

from liquefy_plot.registry import Figure, PlotError
from liquefy_plot.results import read_csv
from liquefy_plot.style import new_figure


def _history(results_dir):
    return read_csv(Path(results_dir) / "history.csv")


def _series(results_dir, quantity, ylabel, title):
    table = _history(results_dir)
    names = [n for n in table.names if n.endswith("." + quantity)]
    if not names:
        raise PlotError(f"{results_dir}: no recorder column ending in '.{quantity}'")
    # Static stages all sit at t = 0 (before the reference state of the excess pressures):
    # draw from the last of them on.
    time = table["time_s"]
    start = int(np.nonzero(time == time[0])[0][-1]) if len(time) else 0
    fig, ax = new_figure()
    for name in names:
        ax.plot(time[start:], table[name][start:], label=name.split(".")[0])
    ax.set_xlabel("t (s)")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend()
    return fig


def acceleration(results_dir):
    return _series(results_dir, "ax_g", "$a_x$ (g)", "horizontal acceleration")


def excess_pore_pressure(results_dir):
    return _series(results_dir, "du_kpa", r"$\Delta u$ (kPa)", "excess pore pressure")


def displacement(results_dir):
    return _series(results_dir, "ux_m", "$u_x$ (m)", "horizontal displacement")


def zone_p(results_dir):
    return _series(results_dir, "p_kpa", "$p'$ (kPa)", "mean effective stress (zones)")


def zone_tau(results_dir):
    return _series(results_dir, "tau_xz_kpa", r"$\tau_{xz}$ (kPa)", "shear stress (zones)")


def zone_l(results_dir):
    return _series(results_dir, "l", "$l$", "strain liquefaction factor (zones)")


def spectra(results_dir):
    path = Path(results_dir) / "spectra.csv"
    table = read_csv(path)
    fig, ax = new_figure()
    for name in table.names[1:]:
        ax.plot(table["period_s"], table[name], label=name.split(".")[0])
    ax.set_xscale("log")
    ax.set_xlabel("T (s)")
    ax.set_ylabel("$S_a$ (g), 5 % damping")
    ax.set_title("pseudo-acceleration response spectra")
    ax.legend()
    return fig


FIGURES = [
    Figure("acceleration", acceleration),
    Figure("excess_pore_pressure", excess_pore_pressure),
    Figure("displacement", displacement),
    Figure("zone_p", zone_p),
    Figure("zone_tau", zone_tau),
    Figure("zone_l", zone_l),
    Figure("spectra", spectra),
]
