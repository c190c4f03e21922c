"""Unit tests of the liquefy_plot helpers (run by ctest as app.python with /usr/bin/python3)."""

import json
import math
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

import matplotlib.pyplot as plt  # noqa: E402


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


COLUMNS = ["step", "stage", "cycle", "eps_xx", "eps_yy", "eps_zz", "gamma_xy", "gamma_yz",
           "gamma_xz", "sig_xx_kpa", "sig_yy_kpa", "sig_zz_kpa", "tau_xy_kpa", "tau_yz_kpa",
           "tau_xz_kpa", "p_kpa", "q_kpa", "eps_a", "eps_v", "eps_q", "void_ratio", "psi", "r_u",
           "l", "substeps", "eta", "iterations", "reversal"]
SANISAND = {"M": 1.26, "c": 0.8, "n_d": 2.5, "e_c0": 0.78, "lambda_c": 0.0287, "xi": 0.7,
            "p_at_kpa": 101.3}


def write_lab_run(folder, stage_type, drainage, rows, gamma_sf=(), title="probe", csr=None):
    """A lab results folder as `liquefy lab` writes it: results.csv (rows of column: value,
    the rest zero), metrics.json with the SANISAND parameters, run.json with the case."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    lines = [",".join(COLUMNS)]
    for row in rows:
        lines.append(",".join(str(row.get(c, 0.0)) for c in COLUMNS))
    (folder / "results.csv").write_text("\n".join(lines) + "\n")
    stage = {"type": stage_type, "drainage": drainage,
             "gamma_sf_per_half_cycle": list(gamma_sf)}
    metrics = {"model": "sanisand (ottawa-f65)", "stages": [stage],
               "material": {"parameters": {k: {"unit": "-", "value": v}
                                           for k, v in SANISAND.items()}}}
    (folder / "metrics.json").write_text(json.dumps(metrics))
    case_stage = {"type": stage_type, "drainage": drainage}
    if csr is not None:
        case_stage["csr"] = csr
    run = {"result_type": "lab", "case_name": "probe-file",
           "case": {"title": title, "stage": [case_stage]}}
    (folder / "run.json").write_text(json.dumps(run))
    return folder


def drained_triaxial_rows():
    rows = []
    for i in range(11):
        eps_a = 0.001 * i
        p = 100.0 + 30.0 * i
        rows.append({"step": i, "eps_a": eps_a, "eps_v": 0.0004 * i - 0.00005 * i * i,
                     "p_kpa": p, "q_kpa": 90.0 * i, "void_ratio": 0.6 - 0.001 * i,
                     "psi": -0.15 if i == 0 else -0.14, "sig_zz_kpa": p + 60.0 * i})
    return rows


def undrained_dss_rows():
    rows = []
    for i in range(9):
        tau = 15.0 * math.sin(i * math.pi / 4)
        rows.append({"step": i, "cycle": 0.5 * (i // 2), "gamma_xz": 0.001 * tau / 15.0,
                     "tau_xz_kpa": tau, "sig_zz_kpa": 100.0 - 8.0 * i, "p_kpa": 68.0 - 5.0 * i,
                     "r_u": 0.08 * i, "l": 0.01 * i, "void_ratio": 0.6, "psi": -0.1,
                     "reversal": 1 if i in (2, 6) else 0})
    return rows


class LabFigures(unittest.TestCase):
    """The lab figures an engineer expects (issue 17 item 13): read back from the figure."""

    @classmethod
    def setUpClass(cls):
        cls.figures = {f.name: f.make for f in figures_for("lab")}

    def make(self, name, folder):
        fig = self.figures[name](folder)
        if fig is not None:
            self.addCleanup(plt.close, fig)
        return fig

    def data_lines(self, ax):
        return [line for line in ax.get_lines() if line.get_gid() != "reference"]

    def reference(self, ax, fragment):
        found = [line for line in ax.get_lines()
                 if line.get_gid() == "reference" and fragment in line.get_label()]
        self.assertEqual(len(found), 1, [line.get_label() for line in ax.get_lines()])
        return found[0]

    def test_drained_triaxial(self):
        with tempfile.TemporaryDirectory() as d:
            run = write_lab_run(d, "triaxial", "drained", drained_triaxial_rows())
            path = self.make("stress_path", run)
            ax = path.axes[0]
            self.assertEqual((ax.get_xlabel(), ax.get_ylabel()), ("$p'$ [kPa]", "$q$ [kPa]"))
            self.assertEqual(len(self.data_lines(ax)), 1)
            critical = self.reference(ax, "critical state")
            x, y = critical.get_data()
            self.assertAlmostEqual(y[-1] / x[-1], 1.26)
            dilatancy = self.reference(ax, "dilatancy")
            x, y = dilatancy.get_data()
            self.assertAlmostEqual(y[-1] / x[-1], 1.26 * math.exp(2.5 * -0.15))
            title = path._suptitle.get_text()
            for fragment in ("probe", "sanisand (ottawa-f65)", "$e_0$ = 0.6", "$p'_0$ = 100 kPa"):
                self.assertIn(fragment, title)

            strain = self.make("stress_strain", run).axes[0]
            self.assertEqual(strain.get_xlabel(), r"$\varepsilon_a$ [%]")
            self.assertAlmostEqual(self.data_lines(strain)[0].get_xdata()[-1], 1.0)  # 1 %

            volumetric = self.make("volumetric", run).axes[0]
            self.assertEqual(volumetric.get_ylabel(), r"$\varepsilon_v$ [%]")
            self.assertAlmostEqual(self.data_lines(volumetric)[0].get_ydata()[10], -0.1)  # %

            e_log_p = self.make("e_log_p", run).axes[0]
            self.assertEqual(e_log_p.get_xscale(), "log")
            self.assertEqual(e_log_p.get_ylabel(), "void ratio $e$")
            x, y = self.reference(e_log_p, "critical state").get_data()
            self.assertAlmostEqual(y[0], 0.78 - 0.0287 * (x[0] / 101.3) ** 0.7)
            labels = [e_log_p.xaxis.get_major_formatter()(v, 0) for v in (100, 200, 500)]
            self.assertEqual(labels, ["100", "200", "500"])

            # Drained: no r_u or gamma_sf panels at all, and no files for them.
            for name in ("ru_n", "gamma_sf_n", "gamma_sf_l"):
                self.assertIsNone(self.make(name, run), name)
            written, failures = render(run)
            self.assertEqual(failures, [])
            self.assertEqual(sorted(p.name for p in written),
                             ["e_log_p.png", "stress_path.png", "stress_strain.png",
                              "volumetric.png"])

    def test_undrained_simple_shear(self):
        with tempfile.TemporaryDirectory() as d:
            run = write_lab_run(d, "simple_shear", "undrained", undrained_dss_rows(),
                                gamma_sf=[0.0, 0.002, 0.004], csr=0.15)
            path = self.make("stress_path", run)
            ax = path.axes[0]
            self.assertEqual((ax.get_xlabel(), ax.get_ylabel()),
                             (r"$\sigma'_v$ [kPa]", r"$\tau_{xz}$ [kPa]"))
            self.assertIn("CSR = 0.15", path._suptitle.get_text())
            self.assertIn(r"$\sigma'_{v0}$ = 100 kPa", path._suptitle.get_text())
            loops = self.make("stress_strain", run).axes[0]
            self.assertEqual(loops.get_xlabel(), r"$\gamma_{xz}$ [%]")
            self.assertAlmostEqual(max(self.data_lines(loops)[0].get_xdata()), 0.1)  # 0.1 %
            ru = self.make("ru_n", run).axes[0]
            self.assertEqual((ru.get_xlabel(), ru.get_ylabel()), ("$N$ [cycles]", "$r_u$"))
            n = self.data_lines(ru)[0].get_xdata()
            self.assertTrue(all(b > a for a, b in zip(n, n[1:])), "r_u-N rises, no stairs")
            self.assertIsNone(self.make("volumetric", run))
            self.assertIsNone(self.make("e_log_p", run))
            sf = self.make("gamma_sf_n", run).axes[0]
            self.assertEqual(list(self.data_lines(sf)[0].get_ydata()), [0.0, 0.2, 0.4])

    def test_sweep_overlay_draws_the_material_lines_once(self):
        with tempfile.TemporaryDirectory() as d:
            a = write_lab_run(Path(d) / "a", "triaxial", "drained", drained_triaxial_rows())
            b = write_lab_run(Path(d) / "b", "triaxial", "drained", drained_triaxial_rows())
            combined = overlay([self.make("stress_path", a), self.make("stress_path", b)],
                               ["e0=0.6", "e0=0.7"])
            self.addCleanup(plt.close, combined)
            ax = combined.axes[0]
            self.assertEqual(len(self.data_lines(ax)), 2)
            self.reference(ax, "critical state")
            self.assertEqual(combined._suptitle.get_text(), "probe")
            self.assertIsNone(overlay([None, None], ["x", "y"]))


class LabSweepFigures(unittest.TestCase):
    def write_sweep(self, folder, with_csr=True):
        header = ["member", "folder", "model"] + (["stage.0.csr"] if with_csr else ["x"]) + [
            "stage.0.cycles_to_gamma_sa_3pct", "stage.0.cycles_to_liquefaction",
            "stage.0.half_cycles"]
        rows = [["0", "member-00", "m", "0.1", "30", "25", "80"],
                ["1", "member-01", "m", "0.2", "4", "3", "10"],
                ["2", "member-02", "m", "0.05", "", "", "400"]]
        text = "\n".join(",".join(r) for r in [header] + rows) + "\n"
        (Path(folder) / "sweep.csv").write_text(text)

    def test_csr_n_has_a_readable_log_axis_and_open_markers(self):
        from liquefy_plot.figures.lab_sweep import FIGURES
        make = {f.name: f.make for f in FIGURES}
        with tempfile.TemporaryDirectory() as d:
            self.write_sweep(d)
            fig = make["csr_n"](d)
            self.addCleanup(plt.close, fig)
            ax = fig.axes[0]
            self.assertEqual(ax.get_xscale(), "log")
            self.assertEqual((ax.get_xlabel(), ax.get_ylabel()), ("$N$ [cycles]", "CSR"))
            labels = [ax.xaxis.get_major_formatter()(v, 0) for v in (1, 2, 5, 10, 20, 100)]
            self.assertEqual(labels, ["1", "2", "5", "10", "20", "100"])
            reached, not_reached = ax.get_lines()[:2]
            self.assertEqual(sorted(reached.get_xdata()[~numpy.isnan(reached.get_xdata())]),
                             [4.0, 30.0])
            self.assertEqual(list(not_reached.get_xdata()), [200.0])  # 400 half-cycles
            self.assertEqual(not_reached.get_markerfacecolor(), "none")

    def test_no_placeholder_figures(self):
        from liquefy_plot.figures.lab_sweep import FIGURES
        make = {f.name: f.make for f in FIGURES}
        with tempfile.TemporaryDirectory() as d:
            self.write_sweep(d, with_csr=False)
            for name in ("csr_n", "csr_n_liquefaction", "iso_error_maps"):
                self.assertIsNone(make[name](d), name)


if __name__ == "__main__":
    unittest.main()
