"""``liquefy.calibrate(case)``: the calibration of ``liquefy calibrate CASE.toml`` from Python
(docs/calibrate.md), through the same runner in this process: the same results folder
(evaluations.csv, calibration.json, fit.csv, material.toml, the preset file, run.json) and the
same resume from an earlier folder's evaluations.csv."""

import json
import os
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from .errors import InputError
from .results import Results
from .run import run


@dataclass
class CalibrationResult:
    """What a calibration found: ``parameters`` (key → fitted value, e.g.
    ``{"material.x": 4.7}``), ``objective`` and ``objective_start`` (F of (C4) at the optimum
    and at the start), ``evaluations`` (asked by the optimizer, ``cached`` of them answered
    from evaluations.csv without running: a resumed run's, or a point asked twice), ``termination`` (NLopt's reason), ``targets`` (per
    target: name, metric and per member the target, tolerance, start and best values,
    ``within_tolerance``), ``material_toml`` (the fitted ``[material]`` fragment, ready to
    paste), ``preset_file`` (its named preset file), ``report`` (all of calibration.json) and
    ``results`` (the folder as :class:`liquefy.Results`)."""

    parameters: dict
    objective: float
    objective_start: float
    evaluations: int
    cached: int
    termination: str
    targets: list
    material_toml: str
    preset_file: Path
    report: dict = field(repr=False)
    results: Results = field(repr=False)

    @property
    def within_tolerance(self):
        """True when every member of every target is within its tolerance at the optimum."""
        return all(m.get("within_tolerance", False) for t in self.targets for m in t["members"])


def _command_of_file(path):
    """The command the runner would pick for a case file: its ``command`` key, else the name
    of its folder (as ``liquefy.run``)."""
    try:
        with open(path, "rb") as f:
            table = tomllib.load(f)
    except FileNotFoundError:
        raise InputError(f"{path}: no such case file", file=str(path)) from None
    except tomllib.TOMLDecodeError as e:
        raise InputError(f"{path}: {e}", file=str(path)) from None
    return table.get("command", Path(path).resolve().parent.name)


def calibrate(case, *, set=None, out=None, reduced=False, quiet=True, check=True):
    """Runs a calibration case (a file's path, or a dict with the file's tables) and returns a
    :class:`CalibrationResult`.

    ``set``: overrides as for :func:`liquefy.run`, e.g. ``["calibration.max_evaluations=10"]``.
    ``out``: the results folder (default ``runs/<case>-<UTC timestamp>``); a folder holding an
    earlier run's evaluations.csv of the same calibration resumes it. ``reduced``: the case's
    ``[reduced]`` overrides. ``quiet``: no progress line (the default here). ``check``: raise
    :class:`liquefy.RunFailed` when a ``[[check]]`` of the case failed. Bad input raises
    :class:`liquefy.InputError` naming the key, as the CLI's exit 2.
    """
    if isinstance(case, dict):
        command = case.get("command", "calibrate")
        if command != "calibrate":
            raise InputError(f"liquefy.calibrate runs calibration cases, not {command!r} ones",
                             key="command", allowed='"calibrate"')
        case = {"command": "calibrate", **case}
    else:
        command = _command_of_file(os.fspath(case))
        if command != "calibrate":
            raise InputError(f"{os.fspath(case)}: a {command!r} case, not a calibration (give it "
                             f'command = "calibrate" or put it in a folder named calibrate)',
                             file=os.fspath(case), key="command", allowed='"calibrate"')
    results = run(case, set=set, out=out, reduced=reduced, quiet=quiet, check=check)
    report = json.loads((results.path / "calibration.json").read_text())
    summary = results.run.get("summary", {})
    best = {p["key"]: p["best"] for p in report.get("parameters", []) if "best" in p}
    preset = [name for name in summary.get("files", []) if name.endswith(".preset.toml")]
    material = results.path / "material.toml"
    objective = report.get("objective") or {}
    return CalibrationResult(
        parameters=best,
        objective=float(objective.get("best", float("nan"))),
        objective_start=float(objective.get("start", float("nan"))),
        evaluations=int(report.get("evaluations", 0)),
        cached=int(report.get("cached_evaluations", 0)),
        termination=str(report.get("termination", "")),
        targets=report.get("targets", []),
        material_toml=material.read_text() if material.is_file() else "",
        preset_file=results.path / preset[0] if preset else None,
        report=report,
        results=results,
    )
