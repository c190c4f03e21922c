#include "continuum/recorders.hpp"

#include <cmath>

#include "io/csv.hpp"
#include "io/vtk.hpp"

namespace liquefy::continuum {

namespace {

// Every stress, strain and pore pressure is compression positive (soil mechanics), so τ_xz and
// γ_xz have the same sign; stresses in kPa; the zone's τ_xz, σ'_ij in the model's x–z frame
// (y out of plane).
const std::vector<io::ColumnDoc> kNodeColumnDocs = {
    {"ux_m", "horizontal displacement (x along the dip, down-slope positive), m"},
    {"uz_m", "vertical displacement (up positive), m"},
    {"vx_m_per_s", "horizontal velocity, m/s"},
    {"vz_m_per_s", "vertical velocity, m/s"},
    {"ax_g", "horizontal acceleration, g"},
    {"az_g", "vertical acceleration, g"},
    {"u_kpa", "pore pressure (compression positive), kPa"},
    {"du_kpa", "excess pore pressure over the stage marked reference = true, kPa"},
    {"r_u",
     "excess pore pressure ratio du / sigma'_v0 (sigma'_v0: mean of the node's zones at the "
     "reference stage)"}};
const std::vector<io::ColumnDoc> kZoneColumnDocs = {
    {"sig_xx_kpa", "horizontal effective stress sigma'_xx (compression positive), kPa"},
    {"sig_zz_kpa", "vertical effective stress sigma'_zz, kPa"},
    {"sig_yy_kpa", "out-of-plane effective stress sigma'_yy, kPa"},
    {"tau_xz_kpa", "shear stress tau_xz (same sign as gamma_xz), kPa"},
    {"p_kpa", "mean effective stress p', kPa"},
    {"q_kpa", "deviatoric stress q (von Mises), kPa"},
    {"gamma_xz",
     "engineering shear strain gamma_xz since the reference stage (compression positive)"},
    {"eps_v", "volumetric strain since the reference stage (compression positive)"},
    {"void_ratio", "void ratio"},
    {"u_kpa", "zone pore pressure (mean of its four nodes), kPa"},
    {"l", "SANISAND-Sf liquefaction factor l (0 with Sf off, NaN for models without it)"},
    {"p_in_kpa",
     "SANISAND p_in, the mean effective stress at the last load reversal, kPa (NaN for other "
     "models)"}};
// A group recorder: the resultant of the reactions at the group's supported or prescribed
// components (per metre out of plane: a footing's load) and the group's mean displacement.
const std::vector<io::ColumnDoc> kGroupColumnDocs = {
    {"fx_kn", "horizontal reaction resultant of the group per metre out of plane, kN"},
    {"fz_kn", "vertical reaction resultant per metre out of plane, kN"},
    {"ux_m", "mean horizontal displacement of the group, m"},
    {"uz_m", "mean vertical displacement of the group, m"}};

std::vector<std::string> names_of(const std::vector<io::ColumnDoc>& docs) {
  std::vector<std::string> names;
  for (const auto& d : docs) names.push_back(d.name);
  return names;
}

/// Mean of a state variable over a zone's four triangles; NaN while the zone's current model
/// has no such variable (e.g. SANISAND's ψ during a Mohr–Coulomb construction stage).
double zone_state_variable(const Model& model, int z, std::string_view name) {
  double sum = 0.0;
  for (int t = 0; t < 4; ++t) {
    const auto value =
        material::state_variable(model.zone_model(z), model.triangle_state(z, t), name);
    if (!value) return std::nan("");
    sum += 0.25 * *value;
  }
  return sum;
}

}  // namespace

const std::vector<io::ColumnDoc>& recorder_column_docs(RecorderKind kind) {
  if (kind == RecorderKind::node) return kNodeColumnDocs;
  if (kind == RecorderKind::zone) return kZoneColumnDocs;
  return kGroupColumnDocs;
}

const std::vector<std::string>& recorder_columns(RecorderKind kind) {
  static const std::vector<std::string> node = names_of(kNodeColumnDocs),
                                        zone = names_of(kZoneColumnDocs),
                                        group = names_of(kGroupColumnDocs);
  if (kind == RecorderKind::node) return node;
  if (kind == RecorderKind::zone) return zone;
  return group;
}

void sample(const Model& model, const Recorder& r, std::vector<double>& row) {
  if (r.kind == RecorderKind::group) {
    const std::vector<int>& nodes = model.grid().node_group(r.group);
    std::array<double, 4> sum{};
    for (int n : nodes) {
      const auto f = model.reaction(n), d = model.displacement(n);
      sum[0] += f[0];
      sum[1] += f[1];
      sum[2] += d[0];
      sum[3] += d[1];
    }
    const double count = static_cast<double>(nodes.size());
    for (double x : {sum[0] / 1e3, sum[1] / 1e3, sum[2] / count, sum[3] / count}) row.push_back(x);
    return;
  }
  if (r.kind == RecorderKind::node) {
    const int n = r.index;
    const auto d = model.displacement(n), v = model.velocity(n), a = model.acceleration(n);
    for (double x : {d[0], d[1], v[0], v[1], a[0] / kGravityUnits, a[1] / kGravityUnits,
                     model.pore_pressure(n) / 1e3, model.excess_pore_pressure(n) / 1e3,
                     model.pore_pressure_ratio(n)}) {
      row.push_back(x);
    }
    return;
  }
  const int z = r.index;
  const Sym3 s = model.effective_stress(z);
  for (double x :
       {s(0, 0) / 1e3, s(2, 2) / 1e3, s(1, 1) / 1e3, s(0, 2) / 1e3, tensor::mean(s) / 1e3,
        tensor::von_mises(s) / 1e3, model.shear_strain(z), model.volumetric_strain(z),
        model.zone_void_ratio(z), model.zone_pore_pressure(z) / 1e3,
        zone_state_variable(model, z, "l"), zone_state_variable(model, z, "p_in") / 1e3}) {
    row.push_back(x);
  }
  for (const std::string& name : r.state) row.push_back(zone_state_variable(model, z, name));
}

void write_vtk(const Model& model, const std::filesystem::path& path) {
  io::VtkUnstructuredGrid vtk;
  const Grid& g = model.grid();
  std::vector<Vec3> disp, vel;
  std::vector<double> u, du, ru;
  for (int n = 0; n < model.node_count(); ++n) {
    // VTK is 3D: x along the dip, y up (the model's z), so ParaView's default view fits; the
    // third axis is the model's out-of-plane y.
    vtk.points.push_back(Vec3(g.nodes[n].x, g.nodes[n].z, 0.0));
    disp.push_back(Vec3(model.displacement(n)[0], model.displacement(n)[1], 0.0));
    vel.push_back(Vec3(model.velocity(n)[0], model.velocity(n)[1], 0.0));
    u.push_back(model.pore_pressure(n) / 1e3);
    du.push_back(model.excess_pore_pressure(n) / 1e3);
    ru.push_back(model.pore_pressure_ratio(n));
  }
  std::vector<Sym3> stress;
  std::vector<double> p, q, l, p_in, e;
  for (int z = 0; z < model.zone_count(); ++z) {
    const auto& c = g.zones[z];
    vtk.add_cell(io::VtkCellType::quad, {c[0], c[1], c[2], c[3]});
    const Sym3 s = model.effective_stress(z) / 1e3;
    // The tensor in the VTK axes (x, z up, y out of plane): XX = σ'_xx, YY = σ'_zz,
    // ZZ = σ'_yy, XY = τ_xz.
    stress.push_back(tensor::from_components(s(0, 0), s(2, 2), s(1, 1), s(0, 2), s(1, 2), s(0, 1)));
    p.push_back(tensor::mean(s));
    q.push_back(tensor::von_mises(s));
    l.push_back(zone_state_variable(model, z, "l"));
    p_in.push_back(zone_state_variable(model, z, "p_in") / 1e3);
    e.push_back(model.zone_void_ratio(z));
  }
  vtk.add_point_vector("displacement_m", disp);
  vtk.add_point_vector("velocity_m_per_s", vel);
  vtk.add_point_scalar("pore_pressure_kpa", u);
  vtk.add_point_scalar("excess_pore_pressure_kpa", du);
  vtk.add_point_scalar("r_u", ru);
  vtk.add_cell_tensor("effective_stress_kpa", stress);
  vtk.add_cell_scalar("p_kpa", p);
  vtk.add_cell_scalar("q_kpa", q);
  vtk.add_cell_scalar("l", l);
  vtk.add_cell_scalar("p_in_kpa", p_in);
  vtk.add_cell_scalar("void_ratio", e);
  vtk.write(path);
}

std::vector<std::string> history_columns(const std::vector<Recorder>& recorders) {
  std::vector<std::string> columns = {"time_s", "stage"};
  for (const Recorder& r : recorders) {
    for (const auto& c : recorder_columns(r.kind)) columns.push_back(r.name + "." + c);
    for (const auto& c : r.state) columns.push_back(r.name + "." + c);
  }
  return columns;
}

double zero_crossing_frequency(const std::vector<double>& time, const std::vector<double>& v) {
  std::vector<double> crossings;
  for (std::size_t i = 1; i < v.size(); ++i) {
    if ((v[i] < 0) != (v[i - 1] < 0) && v[i] != v[i - 1]) {
      crossings.push_back(time[i - 1] + (time[i] - time[i - 1]) * v[i - 1] / (v[i - 1] - v[i]));
    }
  }
  if (crossings.size() < 3) return std::nan("");
  return 0.5 * static_cast<double>(crossings.size() - 1) / (crossings.back() - crossings.front());
}

void add_statistics(const Series& series, const std::vector<std::string>& columns, RowRange rows,
                    const std::string& prefix, std::map<std::string, double>& quantities) {
  if (rows.end > series.rows.size() || rows.begin >= rows.end) return;
  for (std::size_t c = 2; c < columns.size(); ++c) {
    double mx = -1e300, mn = 1e300, absmax = -1, at = 0;
    std::vector<double> time, values;
    for (std::size_t i = rows.begin; i < rows.end; ++i) {
      const double v = series.rows[i][c];
      if (!std::isfinite(v)) continue;
      mx = std::max(mx, v);
      mn = std::min(mn, v);
      if (std::abs(v) > absmax) {
        absmax = std::abs(v);
        at = series.time[i];
      }
      time.push_back(series.time[i]);
      values.push_back(v);
    }
    if (values.empty()) continue;
    const std::string name = prefix + columns[c];
    if (std::isfinite(series.rows[rows.end - 1][c]))
      quantities[name + ".final"] = series.rows[rows.end - 1][c];
    quantities[name + ".max"] = mx;
    quantities[name + ".min"] = mn;
    quantities[name + ".absmax"] = absmax;
    quantities[name + ".time_of_absmax"] = at;
    const double f = zero_crossing_frequency(time, values);
    if (std::isfinite(f)) quantities[name + ".zero_crossing_frequency_hz"] = f;
  }
}

TimeSeries recorded_series(const Series& series, std::size_t column, RowRange rows) {
  TimeSeries a;
  for (std::size_t i = rows.begin; i < rows.end && i < series.rows.size(); ++i) {
    // A record at the stage start repeats the previous stage's last time.
    if (!a.time.empty() && !(series.time[i] > a.time.back())) continue;
    a.time.push_back(series.time[i]);
    a.value.push_back(series.rows[i][column]);
  }
  return a;
}

bool write_spectra(const Series& series, const std::vector<std::string>& columns, RowRange rows,
                   const std::vector<std::pair<std::string, TimeSeries>>& inputs,
                   const std::vector<double>& periods, const std::filesystem::path& path) {
  std::vector<std::string> spectrum_columns = {"period_s"};
  std::vector<std::vector<double>> spectra;
  for (const auto& [name, acceleration] : inputs) {
    if (acceleration.time.size() < 3) continue;
    spectrum_columns.push_back(name + ".sa_g");
    spectra.push_back(response_spectrum(acceleration, periods, 0.05));
  }
  for (std::size_t c = 2; c < columns.size(); ++c) {
    if (!columns[c].ends_with(".ax_g")) continue;
    const TimeSeries a = recorded_series(series, c, rows);
    if (a.time.size() < 3) continue;
    spectrum_columns.push_back(columns[c].substr(0, columns[c].size() - 5) + ".sa_g");
    spectra.push_back(response_spectrum(a, periods, 0.05));
  }
  if (spectra.empty()) return false;
  io::CsvWriter out(path, spectrum_columns);
  for (std::size_t i = 0; i < periods.size(); ++i) {
    std::vector<double> r = {periods[i]};
    for (const auto& s : spectra) r.push_back(s[i]);
    out.row(r);
  }
  out.finalize();
  return true;
}

}  // namespace liquefy::continuum
