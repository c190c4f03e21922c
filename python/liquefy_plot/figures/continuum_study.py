"""Figures of a continuum study (`liquefy continuum` on a case with [[variant]]s, e.g. the
LEAP-UCD-2017 slope with the reference model and SANISAND-Sf): every figure puts the models
side by side, one column each, on shared axes. The sensors come from summary.json (the case's
[summary] lists), the fields from the VTK snapshots of each variant's folder, the Sf
thresholds p_th and p_inr from summary.json's materials (docs/leap.md lists the figures)."""

import base64
import json
import struct
import xml.etree.ElementTree as ElementTree
from pathlib import Path

import numpy as np
from matplotlib.collections import PolyCollection
from matplotlib.tri import Triangulation

from liquefy_plot.registry import Figure, PlotError
from liquefy_plot.results import read_csv
from liquefy_plot.style import new_figure


# ----- reading -----------------------------------------------------------------------------

def _summary(results_dir):
    path = Path(results_dir) / "summary.json"
    if not path.is_file():
        raise PlotError(f"{results_dir}: no summary.json (not a continuum study folder)")
    return json.loads(path.read_text())


def _members(results_dir):
    """[(folder, label)] of the variants that have results."""
    members = []
    for v in _summary(results_dir)["variants"]:
        folder = Path(results_dir) / v["name"]
        if (folder / "history.csv").is_file():
            members.append((folder, v.get("label") or v["name"]))
    if not members:
        raise PlotError(f"{results_dir}: no variant folder with a history.csv")
    return members


def _statistics_stage(member):
    path = Path(member) / "statistics.json"
    if not path.is_file():
        raise PlotError(f"{member}: no statistics.json (the run did not reach a dynamic stage)")
    return json.loads(path.read_text())


def _dynamic(member):
    """history.csv rows from the statistics (shaking) stage on, time from its start."""
    table = read_csv(Path(member) / "history.csv")
    stage = _statistics_stage(member)
    mask = np.asarray(table["stage"]) >= stage["stage"]
    rows = {name: np.asarray(table[name])[mask] for name in table.names}
    rows["t"] = rows["time_s"] - stage["start_s"]
    return rows, stage


def _column(rows, name, member):
    if name not in rows:
        raise PlotError(f"{member}: history.csv has no column '{name}'")
    return rows[name]


_DTYPES = {"Float64": "<f8", "Float32": "<f4", "Int64": "<i8", "Int32": "<i4", "UInt8": "u1"}


def read_vtu(path):
    """points (n×3), quads (m×4), point data and cell data (name → array) of a .vtu written by
    liquefy (inline base64 binary, UInt64 headers; ascii also read)."""
    root = ElementTree.parse(path).getroot()
    piece = root.find("UnstructuredGrid/Piece")

    def values(element):
        kind = _DTYPES[element.get("type")]
        components = int(element.get("NumberOfComponents", "1"))
        if element.get("format") == "binary":
            raw = base64.b64decode("".join(element.text.split()))
            count = struct.unpack("<Q", raw[:8])[0]
            data = np.frombuffer(raw[8:8 + count], dtype=kind)
        else:
            data = np.array(element.text.split(), dtype=kind)
        return data.reshape(-1, components) if components > 1 else data

    points = values(piece.find("Points/DataArray"))
    cells = {a.get("Name"): values(a) for a in piece.find("Cells")}
    quads = cells["connectivity"].reshape(-1, 4)
    point_data = {a.get("Name"): values(a) for a in piece.find("PointData") or []}
    cell_data = {a.get("Name"): values(a) for a in piece.find("CellData") or []}
    return points, quads, point_data, cell_data


def _snapshots(member):
    """[(time_s, path)] from grid.pvd."""
    pvd = Path(member) / "grid.pvd"
    if not pvd.is_file():
        raise PlotError(f"{member}: no grid.pvd")
    root = ElementTree.parse(pvd).getroot()
    return [(float(d.get("timestep")), Path(member) / d.get("file"))
            for d in root.iter("DataSet")]


def _snapshot_at(member, time_s, last=False):
    """The snapshot at model time `time_s` (the last one at that time when `last`)."""
    shots = _snapshots(member)
    matches = [p for t, p in shots if abs(t - time_s) < 1e-6]
    if not matches:
        near = min(shots, key=lambda s: abs(s[0] - time_s))
        if abs(near[0] - time_s) > 0.05:
            raise PlotError(f"{member}: no snapshot near t = {time_s:g} s")
        matches = [near[1]]
    return matches[-1] if last else matches[0]


# ----- drawing helpers ---------------------------------------------------------------------

def _grid(rows, members, height=2.0, width=4.2, sharey="row"):
    fig, axes = new_figure(rows, len(members), figsize=(width * len(members), height * rows),
                           sharex=True, sharey=sharey, squeeze=False)
    for col, (_, label) in enumerate(members):
        axes[0][col].set_title(label)
    return fig, axes


def _zone_polygons(points, quads):
    return [points[q][:, :2] for q in quads]


def _field_panels(results_dir, title, panels, cmap="viridis", symmetric=False):
    """panels: [(row label, {member: (kind, xy, values, quads)})] drawn as zone polygons
    (kind "cell") or filled contours over the nodes (kind "point"), one colour scale per row."""
    members = _members(results_dir)
    fig, axes = new_figure(len(panels), len(members),
                           figsize=(5.2 * len(members), 1.9 * len(panels) + 0.6), squeeze=False)
    for row, (label, per_member) in enumerate(panels):
        values = np.concatenate([v[2][np.isfinite(v[2])] for v in per_member.values()])
        lo, hi = (float(values.min()), float(values.max())) if values.size else (0.0, 1.0)
        if symmetric:
            lo, hi = -max(abs(lo), abs(hi)), max(abs(lo), abs(hi))
        if hi <= lo:
            hi = lo + 1e-12
        mappable = None
        for col, (member, name) in enumerate(members):
            ax = axes[row][col]
            kind, points, data, quads = per_member[member]
            if kind == "cell":
                collection = PolyCollection(_zone_polygons(points, quads), array=data, cmap=cmap,
                                            edgecolors="face", linewidths=0.2)
                collection.set_clim(lo, hi)
                ax.add_collection(collection)
                mappable = collection
            else:
                triangles = np.vstack([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]])
                tri = Triangulation(points[:, 0], points[:, 1], triangles)
                mappable = ax.tricontourf(tri, data, levels=np.linspace(lo, hi, 17), cmap=cmap,
                                          extend="both")
            ax.set_xlim(points[:, 0].min(), points[:, 0].max())
            ax.set_ylim(points[:, 1].min(), points[:, 1].max() + 0.2)
            ax.set_aspect("equal")
            ax.grid(False)
            if row == 0:
                ax.set_title(name)
            if col == 0:
                ax.set_ylabel("z (m)")
            if row == len(panels) - 1:
                ax.set_xlabel("x (m)")
        fig.colorbar(mappable, ax=axes[row].tolist(), label=label, shrink=0.9)
    fig.suptitle(title)
    return fig


# ----- figures -----------------------------------------------------------------------------

def input_motion(results_dir):
    member = _members(results_dir)[0][0]
    motions = sorted(Path(member).glob("motion_*.csv"))
    if not motions:
        raise PlotError(f"{member}: no motion_<name>.csv (no input motion was applied)")
    stage = _statistics_stage(member)
    spectra = read_csv(Path(member) / "spectra.csv")
    summary = _summary(results_dir)
    f = summary.get("frequency_hz", 1.0)
    fig, (a, b) = new_figure(1, 2, figsize=(11, 3.6))
    for path in motions:
        motion = read_csv(path)
        name = path.stem[len("motion_"):]
        a.plot(motion["time_s"] - stage["start_s"], motion["acc_g"], label=name)
        column = f"input.{name}.sa_g"
        if column in spectra:
            b.plot(spectra["period_s"], spectra[column], label=name)
    a.set_xlabel("t (s)")
    a.set_ylabel("$a_x$ (g)")
    a.set_title("input motion (base and walls)")
    b.axvline(1.0 / f, color="grey", linestyle="--", linewidth=0.8)
    b.set_xscale("log")
    b.set_xlabel("T (s)")
    b.set_ylabel("$S_a$ (g), 5 %")
    b.set_title(f"its spectrum ({f:g} Hz dashed)")
    a.legend()
    return fig


def _sensor_histories(results_dir, kind, column, ylabel, title, relative_to=None):
    members = _members(results_dir)
    sensors = _summary(results_dir)["sensors"][kind]
    if not sensors:
        raise PlotError(f"{results_dir}: summary.json lists no {kind} sensors")
    # Shallowest at the top, as the sensors sit in the model.
    sensors = list(reversed(sensors)) if kind != "displacement" else sensors
    fig, axes = _grid(len(sensors), members, sharey=True)
    for col, (member, _) in enumerate(members):
        rows, _ = _dynamic(member)
        for row, sensor in enumerate(sensors):
            ax = axes[row][col]
            y = _column(rows, f"{sensor}.{column}", member)
            if relative_to and f"{relative_to}.{column}" in rows:
                y = y - rows[f"{relative_to}.{column}"]
            ax.plot(rows["t"], y, linewidth=0.8)
            if col == 0:
                ax.set_ylabel(f"{sensor}\n{ylabel}")
    for ax in axes[-1]:
        ax.set_xlabel("t from the start of shaking (s)")
    fig.suptitle(title)
    return fig


def accelerations(results_dir):
    return _sensor_histories(results_dir, "acceleration", "ax_g", "$a_x$ (g)",
                             "horizontal acceleration")


def excess_pore_pressure(results_dir):
    return _sensor_histories(results_dir, "pore_pressure", "du_kpa", r"$\Delta u$ (kPa)",
                             "excess pore pressure")


def pore_pressure_ratio(results_dir):
    fig = _sensor_histories(results_dir, "pore_pressure", "r_u", "$r_u$",
                            r"excess pore-pressure ratio $r_u = \Delta u/\sigma'_{v0}$")
    for ax in fig.axes:
        ax.axhline(1.0, color="grey", linestyle="--", linewidth=0.6)
    return fig


def lateral_displacement(results_dir):
    return _sensor_histories(results_dir, "displacement", "ux_m", "$u_x - u_{x,base}$ (m)",
                             "lateral displacement relative to the base", relative_to="base")


def spectra(results_dir):
    members = _members(results_dir)
    summary = _summary(results_dir)
    sensors = list(reversed(summary["sensors"]["acceleration"]))
    f = summary.get("frequency_hz", 1.0)
    fig, axes = _grid(len(sensors), members, height=2.2, sharey=True)
    for col, (member, _) in enumerate(members):
        table = read_csv(Path(member) / "spectra.csv")
        inputs = [n for n in table.names if n.startswith("input.")]
        for row, sensor in enumerate(sensors):
            ax = axes[row][col]
            for name in inputs:
                ax.plot(table["period_s"], table[name], color="grey", linestyle=":",
                        linewidth=0.8, label="input")
            ax.plot(table["period_s"], _column(table, f"{sensor}.sa_g", member), label=sensor)
            ax.axvline(1.0 / f, color="grey", linestyle="--", linewidth=0.8)
            ax.set_xscale("log")
            if col == 0:
                ax.set_ylabel(f"{sensor}\n$S_a$ (g)")
    for ax in axes[-1]:
        ax.set_xlabel("T (s)")
    axes[0][0].legend()
    fig.suptitle(f"5 %-damped spectra over the shaking ({f:g} Hz dashed)")
    return fig


def _zone_history(results_dir, zone):
    members = _members(results_dir)
    summary = _summary(results_dir)
    thresholds = next((m for m in summary.get("materials", {}).values()), None)
    quantities = [("p_kpa", "$p'$ (kPa)"), ("tau_xz_kpa", r"$\tau_{xz}$ (kPa)"),
                  ("gamma_xz", r"$\gamma_{xz}$"), ("p_in_kpa", "$p_{in}$ (kPa)"), ("l", "$l$")]
    fig, axes = _grid(len(quantities) + 1, members, height=1.9, sharey="row")
    for col, (member, _) in enumerate(members):
        rows, _ = _dynamic(member)
        for row, (column, label) in enumerate(quantities):
            ax = axes[row][col]
            ax.plot(rows["t"], _column(rows, f"{zone}.{column}", member), linewidth=0.8)
            if thresholds and column in ("p_kpa", "p_in_kpa"):
                ax.axhline(thresholds["p_th_kpa"], color="C3", linestyle="--", linewidth=0.7,
                           label="$p_{th}$")
                ax.axhline(thresholds["p_inr_kpa"], color="C2", linestyle=":", linewidth=0.7,
                           label="$p_{inr}$")
            if col == 0:
                ax.set_ylabel(label)
        ax = axes[-1][col]
        ax.plot(rows[f"{zone}.p_kpa"], rows[f"{zone}.tau_xz_kpa"], linewidth=0.6)
        ax.set_xlabel("$p'$ (kPa)")
        if col == 0:
            ax.set_ylabel(r"$\tau_{xz}$ (kPa)")
    for ax in axes[-2]:
        ax.set_xlabel("t from the start of shaking (s)")
    for row in (0, 3):
        axes[row][0].legend(loc="upper right")
    fig.suptitle(f"zone {zone}: histories and stress path")
    return fig


def _zone_figure(index):
    def make(results_dir):
        zones = _summary(results_dir)["sensors"].get("zones", [])
        if index >= len(zones):
            raise PlotError(f"{results_dir}: fewer than {index + 1} zone recorders")
        return _zone_history(results_dir, zones[index])
    return make


def _cell_field(member, path, name, transform=None):
    points, quads, point_data, cell_data = read_vtu(path)
    if name not in cell_data:
        raise PlotError(f"{path}: no cell field '{name}'")
    values = cell_data[name]
    return ("cell", points, transform(values) if transform else values, quads)


def _point_field(member, path, name, transform=None):
    points, quads, point_data, cell_data = read_vtu(path)
    if name not in point_data:
        raise PlotError(f"{path}: no point field '{name}'")
    values = point_data[name]
    return ("point", points, transform(values) if transform else values, quads)


def effective_stress_before_shaking(results_dir):
    members = _members(results_dir)
    panels = [(r"$\sigma'_h = \sigma'_{xx}$ (kPa)", {}), (r"$\sigma'_v = \sigma'_{zz}$ (kPa)", {})]
    for member, _ in members:
        start = _statistics_stage(member)["start_s"]
        path = _snapshot_at(member, start, last=True)  # the end of the stage before shaking
        # The VTK tensor is in the VTK axes (x, z up, y out of plane): XX = σ'_xx, YY = σ'_zz.
        panels[0][1][member] = _cell_field(member, path, "effective_stress_kpa", lambda s: s[:, 0])
        panels[1][1][member] = _cell_field(member, path, "effective_stress_kpa", lambda s: s[:, 4])
    return _field_panels(results_dir, "effective stresses before shaking", panels, cmap="viridis_r")


def displacement_end_of_shaking(results_dir):
    members = _members(results_dir)
    panels = [("$u_x$ (m)", {})]
    for member, _ in members:
        end = _statistics_stage(member)["end_s"]
        panels[0][1][member] = _point_field(member, _snapshot_at(member, end, last=True),
                                            "displacement_m", lambda d: d[:, 0])
    fig = _field_panels(results_dir, "horizontal displacement and displacement vectors at the "
                        "end of shaking", panels, cmap="RdBu_r", symmetric=True)
    for ax, (member, _) in zip(fig.axes, members):
        points, quads, point_data, _ = read_vtu(
            _snapshot_at(member, _statistics_stage(member)["end_s"], last=True))
        d = point_data["displacement_m"]
        # The largest vector drawn 6 % of the model's length (its length in the legend).
        largest = max(1e-12, float(np.hypot(d[:, 0], d[:, 1]).max()))
        length = 0.06 * float(np.ptp(points[:, 0]))
        q = ax.quiver(points[:, 0], points[:, 1], d[:, 0], d[:, 1], angles="xy",
                      scale_units="xy", scale=largest / length, width=0.003)
        ax.quiverkey(q, 0.8, -0.32, largest, f"{largest:.3g} m", labelpos="W")
    return fig


def _fields_at_times(results_dir, name, label, point, cmap):
    """Four snapshots of the shaking stage (evenly among those written; the last is its end)."""
    members = _members(results_dir)
    stage = _statistics_stage(members[0][0])
    inside = sorted({round(t, 9) for t, _ in _snapshots(members[0][0])
                     if stage["start_s"] + 1e-9 < t <= stage["end_s"] + 1e-9})
    if not inside:
        raise PlotError(f"{members[0][0]}: no snapshot during the shaking stage")
    picks = sorted({inside[round(k * (len(inside) - 1) / 3)] for k in range(4)})
    panels = []
    for t in picks:
        per_member = {}
        for member, _ in members:
            path = _snapshot_at(member, t, last=True)
            reader = _point_field if point else _cell_field
            per_member[member] = reader(member, path, name)
        panels.append((f"{label}, t = {t - stage['start_s']:.3g} s", per_member))
    return _field_panels(results_dir, f"{label} during shaking", panels, cmap=cmap)


def liquefaction_factor_fields(results_dir):
    return _fields_at_times(results_dir, "l", "$l$", False, "magma_r")


def pore_pressure_ratio_fields(results_dir):
    return _fields_at_times(results_dir, "r_u", "$r_u$", True, "viridis")


FIGURES = [
    Figure("input_motion", input_motion),
    Figure("accelerations", accelerations),
    Figure("response_spectra", spectra),
    Figure("excess_pore_pressures", excess_pore_pressure),
    Figure("pore_pressure_ratio", pore_pressure_ratio),
    Figure("lateral_displacement", lateral_displacement),
    Figure("effective_stress_before_shaking", effective_stress_before_shaking),
    Figure("displacement_end_of_shaking", displacement_end_of_shaking),
    Figure("zone_bottom", _zone_figure(0)),
    Figure("zone_middle", _zone_figure(1)),
    Figure("zone_top", _zone_figure(2)),
    Figure("liquefaction_factor_fields", liquefaction_factor_fields),
    Figure("pore_pressure_ratio_fields", pore_pressure_ratio_fields),
]
