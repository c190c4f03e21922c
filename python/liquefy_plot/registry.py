"""Which figures a result type gets: ``figures/<result_type>.py`` declares ``FIGURES``."""

import importlib
import importlib.util
import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Callable


class PlotError(Exception):
    """Bad input to the plotter (no run.json, unknown result type, missing column)."""


@dataclass(frozen=True)
class Figure:
    """One figure: ``make(results_dir: Path) -> matplotlib.figure.Figure``, saved as name.png,
    or None when the figure does not apply to that run (no file is written)."""

    name: str
    make: Callable


_RESULT_TYPE = re.compile(r"^[a-z][a-z0-9_]*$")
_BUILTIN = Path(__file__).resolve().parent / "figures"


def search_path():
    """Folders holding <result_type>.py files: LIQUEFY_FIGURES_PATH first, then the package's."""
    extra = [Path(p) for p in os.environ.get("LIQUEFY_FIGURES_PATH", "").split(os.pathsep) if p]
    return extra + [_BUILTIN]


def known_result_types():
    types = set()
    for folder in search_path():
        if folder.is_dir():
            types.update(p.stem for p in folder.glob("*.py") if _RESULT_TYPE.match(p.stem))
    return sorted(types)


def _load(file, result_type):
    spec = importlib.util.spec_from_file_location(f"liquefy_plot.figures.{result_type}", file)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def figures_for(result_type):
    """The declared figures of ``result_type``, or None when no folder declares it."""
    if not isinstance(result_type, str) or not _RESULT_TYPE.match(result_type):
        raise PlotError(f"invalid result_type {result_type!r} in run.json")
    for folder in search_path():
        file = folder / f"{result_type}.py"
        if file.is_file():
            module = _load(file, result_type)
            figures = getattr(module, "FIGURES", None)
            if not isinstance(figures, (list, tuple)) or not all(
                isinstance(f, Figure) for f in figures
            ):
                raise PlotError(f"{file}: FIGURES must be a list of liquefy_plot.Figure")
            names = [f.name for f in figures]
            if len(set(names)) != len(names):
                raise PlotError(f"{file}: figure names repeat: {names}")
            return list(figures)
    return None
