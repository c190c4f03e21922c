"""Liquefy from Python: element tests, sweeps and any case command, results as numpy arrays.

    import liquefy
    r = liquefy.lab({"material": {"preset": "ottawa-f65", "sf": True},
                     "initial": {"sigma_v0_kpa": 100, "sigma_h0_kpa": 50, "void_ratio": 0.58},
                     "stage": [{"type": "simple_shear", "csr": 0.174, "max_cycles": 10}]})
    r["tau_xz_kpa"], r.metrics["stages"][0]["cycles_to_amplitude"]["3pct"]
    s = liquefy.sweep(case, {"stage.0.csr": [0.15, 0.174, 0.2]})
    d = liquefy.run("examples/dem/00-ci-small.toml", reduced=True)   # any command
    c = liquefy.calibrate("examples/calibrate/01-ottawa-sf-x-cl.toml")  # c.parameters, c.objective
    liquefy.load("runs/…"), liquefy.plot("runs/…")

Everything goes through the C++ readers and drivers of the CLI (docs/python.md).
"""

import os

# OpenMP threads that spin while they wait lose to one thread on a busy machine; libgomp reads
# the policy once, when _liquefy loads it, so it is set before (the CLI does the same; a value
# the user set is kept).
if "GOMP_SPINCOUNT" not in os.environ:
    os.environ.setdefault("OMP_WAIT_POLICY", "passive")

from . import _liquefy  # noqa: E402
from .calibrate import CalibrationResult, calibrate  # noqa: E402
from .errors import InputError, LiquefyError, LiquefyIOError, NumericalError, RunFailed
from .lab import LabResult, SweepMember, SweepResult, lab, sweep
from .material import Material, State
from .results import Results, Table, load, read_csv
from .run import run

__version__ = _liquefy.__version__


def plot(results_dir, out=None):
    """Renders the figures ``liquefy plot`` draws for a results folder (PNG files in
    ``results_dir/figures`` or ``out``); returns their paths. Raises LiquefyError naming the
    figures whose data were broken (the others are still written)."""
    from liquefy_plot.render import render

    written, failures = render(results_dir, out)
    if failures:
        raise LiquefyError("; ".join(failures))
    return written


__all__ = [
    "InputError", "LabResult", "LiquefyError", "LiquefyIOError", "Material", "NumericalError",
    "Results", "State",
    "RunFailed", "SweepMember", "SweepResult", "Table", "lab", "load", "plot", "read_csv",
    "run", "sweep",
]
