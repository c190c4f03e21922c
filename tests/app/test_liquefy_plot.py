"""Unit tests of the liquefy_plot helpers (run by ctest as app.python with /usr/bin/python3)."""

import json
import os
import sys
import tempfile
import unittest
from pathlib import Path

try:
    import matplotlib  # noqa: F401
    import numpy  # noqa: F401
except ImportError:
    print("skipped: /usr/bin/python3 has no matplotlib/numpy (run scripts/setup)")
    sys.exit(77)  # ctest SKIP_RETURN_CODE

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent.parent / "python"))
os.environ["LIQUEFY_FIGURES_PATH"] = str(HERE / "fixtures" / "figures")

from liquefy_plot import PlotError, axis_label, figures_for, read_csv, split_unit  # noqa: E402
from liquefy_plot.render import member_label, overlay, render  # noqa: E402
from liquefy_plot.style import new_figure  # noqa: E402


class Units(unittest.TestCase):
    def test_unit_suffixes(self):
        self.assertEqual(split_unit("p_kpa"), ("p", "kPa"))
        self.assertEqual(split_unit("time_s"), ("time", "s"))
        self.assertEqual(split_unit("v_m_s"), ("v", "m/s"))
        self.assertEqual(split_unit("gamma_sa_pct"), ("gamma_sa", "%"))
        self.assertEqual(split_unit("eps_a"), ("eps_a", ""))
        self.assertEqual(split_unit("e"), ("e", ""))

    def test_axis_labels(self):
        self.assertEqual(axis_label("p_kpa"), "$p$ [kPa]")
        self.assertEqual(axis_label("tau_kpa"), r"$\tau$ [kPa]")
        self.assertEqual(axis_label("eps_a"), r"$\varepsilon_{a}$")
        self.assertEqual(axis_label("time_s"), "time [s]")
        self.assertEqual(axis_label("wall_stress_kpa"), "wall stress [kPa]")


class Csv(unittest.TestCase):
    def test_numeric_and_text_columns(self):
        with tempfile.TemporaryDirectory() as d:
            f = Path(d) / "sweep.csv"
            f.write_text("# comment\nmember,folder,csr\n0,member-0,0.1\n1,member-1,nan\n")
            t = read_csv(f)
            self.assertEqual(t.names, ["member", "folder", "csr"])
            self.assertEqual(list(t["folder"]), ["member-0", "member-1"])
            self.assertAlmostEqual(t["csr"][0], 0.1)
            self.assertNotEqual(t["csr"][1], t["csr"][1])  # NaN
            with self.assertRaisesRegex(PlotError, "no column 'q_kpa'"):
                t["q_kpa"]

    def test_ragged_row_names_the_line(self):
        with tempfile.TemporaryDirectory() as d:
            f = Path(d) / "x.csv"
            f.write_text("a,b\n1,2\n3\n")
            with self.assertRaisesRegex(PlotError, "row 3"):
                read_csv(f)


class Sweeps(unittest.TestCase):
    def test_member_label_from_overrides(self):
        run = {"overrides": ["stage.0.csr=0.12", "material.e0=0.7"]}
        self.assertEqual(member_label(Path("member-0"), run), "csr=0.12, e0=0.7")
        self.assertEqual(member_label(Path("member-3"), {}), "member-3")

    def test_overlay_keeps_every_member_line_with_its_label(self):
        figs = []
        for k in (1.0, 2.0):
            fig, ax = new_figure()
            ax.plot([0, 1, 2], [0, k, 2 * k])
            ax.set_xlabel("x")
            figs.append(fig)
        combined = overlay(figs, ["a", "b"])
        ax = combined.axes[0]
        self.assertEqual(len(ax.get_lines()), 2)
        self.assertEqual([t.get_text() for t in ax.get_legend().get_texts()], ["a", "b"])
        self.assertEqual(list(ax.get_lines()[1].get_ydata()), [0, 2.0, 4.0])
        self.assertEqual(ax.get_xlabel(), "x")

    def test_registry_and_unknown_type(self):
        self.assertEqual([f.name for f in figures_for("test_series")],
                         ["pressure_history", "void_ratio"])
        self.assertIsNone(figures_for("no_such_type"))
        with self.assertRaises(PlotError):
            figures_for("../etc")
        with tempfile.TemporaryDirectory() as d:
            (Path(d) / "run.json").write_text(json.dumps({"result_type": "no_such_type"}))
            with self.assertRaisesRegex(PlotError, "no figures are declared"):
                render(d)


if __name__ == "__main__":
    unittest.main()
