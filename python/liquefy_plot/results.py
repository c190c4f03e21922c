"""Reading results: run.json and CSV time series whose column names carry their unit."""

import csv
import json
import math
from pathlib import Path

import numpy as np

from .registry import PlotError

# Unit suffixes of column names ("p_kpa", "time_s", "gamma_pct") and how axes show them.
# Two-part suffixes come first so "v_m_s" reads as m/s, not as "v_m" in seconds.
UNITS = {
    "m_s2": "m/s²",
    "m_s": "m/s",
    "rad_s": "rad/s",
    "kpa": "kPa",
    "mpa": "MPa",
    "gpa": "GPa",
    "pa": "Pa",
    "kn": "kN",
    "n": "N",
    "s": "s",
    "ms": "ms",
    "m": "m",
    "mm": "mm",
    "kg": "kg",
    "j": "J",
    "hz": "Hz",
    "pct": "%",
    "deg": "°",
    "rad": "rad",
    "g": "g",
}

GREEK = {
    "alpha": r"\alpha",
    "beta": r"\beta",
    "gamma": r"\gamma",
    "delta": r"\delta",
    "eps": r"\varepsilon",
    "epsilon": r"\varepsilon",
    "eta": r"\eta",
    "mu": r"\mu",
    "nu": r"\nu",
    "phi": r"\phi",
    "psi": r"\psi",
    "rho": r"\rho",
    "sigma": r"\sigma",
    "tau": r"\tau",
    "theta": r"\theta",
    "omega": r"\omega",
}


def split_unit(column):
    """("p_kpa") -> ("p", "kPa"); ("eps_a") -> ("eps_a", ""); dimensionless has no unit."""
    parts = column.split("_")
    for n in (2, 1):
        if len(parts) > n:
            suffix = "_".join(parts[-n:]).lower()
            if suffix in UNITS:
                return "_".join(parts[:-n]), UNITS[suffix]
    return column, ""


def _symbol(name):
    """A short name as a math symbol (p, q, eps_a, gamma_sa, r_u); longer names as words."""
    head, _, tail = name.partition("_")
    if head in GREEK or len(head) == 1:
        base = GREEK.get(head, head)
        return f"${base}_{{{tail}}}$" if tail else f"${base}$"
    return name.replace("_", " ")


def axis_label(column):
    """Axis label from a ``name_unit`` column: "p_kpa" -> "$p$ [kPa]"."""
    name, unit = split_unit(column)
    label = _symbol(name)
    return f"{label} [{unit}]" if unit else label


class Table:
    """Columns of a CSV file by name (numpy arrays); ``label(name)`` for axes."""

    def __init__(self, path, names, columns):
        self.path = Path(path)
        self.names = list(names)
        self._columns = columns

    def __getitem__(self, name):
        try:
            return self._columns[name]
        except KeyError:
            raise PlotError(
                f"{self.path}: no column '{name}' (columns: {', '.join(self.names)})"
            ) from None

    def __contains__(self, name):
        return name in self._columns

    def __len__(self):
        return len(next(iter(self._columns.values()))) if self._columns else 0

    @staticmethod
    def label(name):
        return axis_label(name)


def _numbers(texts):
    """A column as floats ("" and "nan" are NaN), or None when some cell is text."""
    values = []
    for text in texts:
        text = text.strip()
        if text in ("", "nan", "NaN"):
            values.append(math.nan)
            continue
        try:
            values.append(float(text))
        except ValueError:
            return None
    return np.array(values, dtype=float)


def read_csv(path):
    """A CSV file with a header row: numeric columns as float arrays, text columns (a
    sweep's member folder, a model label) as string arrays. '#' and blank lines skipped."""
    path = Path(path)
    if not path.is_file():
        raise PlotError(f"{path}: results file not found")
    with path.open(newline="") as handle:
        rows = [r for r in csv.reader(handle) if r and not r[0].lstrip().startswith("#")]
    if not rows:
        raise PlotError(f"{path}: empty file (no header)")
    names = [n.strip() for n in rows[0]]
    for line, row in enumerate(rows[1:], start=2):
        if len(row) != len(names):
            raise PlotError(f"{path}: row {line} has {len(row)} fields, the header {len(names)}")
    columns = {}
    for i, name in enumerate(names):
        cells = [row[i] for row in rows[1:]]
        numbers = _numbers(cells)
        columns[name] = numbers if numbers is not None else np.array([c.strip() for c in cells])
    return Table(path, names, columns)


def read_run(results_dir):
    """The run.json of a results folder as a dict; PlotError when absent or unreadable."""
    manifest = Path(results_dir) / "run.json"
    if not manifest.is_file():
        raise PlotError(f"{results_dir}: no run.json here (is this a liquefy results folder?)")
    try:
        return json.loads(manifest.read_text())
    except (OSError, ValueError) as e:
        raise PlotError(f"{manifest}: unreadable: {e}") from None
