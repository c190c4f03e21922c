#include "continuum/slope_case.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <numbers>
#include <optional>

#include "continuum/model.hpp"
#include "core/cancel.hpp"
#include "core/error.hpp"
#include "core/progress.hpp"
#include "io/csv.hpp"
#include "io/vtk.hpp"
#include "material/sanisand_table.hpp"

namespace liquefy::continuum {

namespace {

using io::Range;
using io::TableReader;

constexpr double kGravityUnits = 9.81;  // accelerations given in g

Polyline read_polyline(TableReader& t, const std::string& prefix) {
  const std::vector<double> zs = t.reals(prefix + "_z", Range::any());
  std::vector<double> xs = t.reals(prefix + "_x", Range::any(), {});
  if (xs.empty() && zs.size() == 1) xs = {0.0};
  if (xs.size() != zs.size()) {
    throw input_error(fmt::format("{}_x and {}_z must have the same length", prefix, prefix),
                      t.context(prefix + "_x"));
  }
  Polyline line;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    if (i > 0 && !(xs[i] > xs[i - 1])) {
      throw input_error(fmt::format("{}_x must increase", prefix), t.context(prefix + "_x"));
    }
    line.vertices.push_back({xs[i], zs[i]});
  }
  return line;
}

Grid read_mesh(TableReader root) {
  TableReader mesh = root.table("mesh");
  LayeredMeshSpec spec;
  spec.x_min = mesh.real("x_min", Range::any(), 0.0);
  spec.x_max = mesh.real("x_max", Range::any());
  spec.zones_wide = static_cast<int>(mesh.integer("zones_wide", 1, 100000));
  spec.z_base = mesh.real("z_base", Range::any(), 0.0);
  for (TableReader layer : mesh.tables("layer", true)) {
    MeshLayer l;
    l.name = layer.string("name");
    l.top = read_polyline(layer, "top");
    l.zones_high = static_cast<int>(layer.integer("zones_high", 1, 100000));
    layer.finish();
    spec.layers.push_back(std::move(l));
  }
  mesh.finish();
  return layered_mesh(spec);
}

struct MaterialEntry {
  std::string name;
  std::string group;
  material::MaterialModel model;
  double density = 0;
  double void_ratio = 0;
  std::optional<double> permeability;
  bool assign = true;
};

MaterialEntry read_material(TableReader t) {
  MaterialEntry m;
  m.name = t.string("name");
  m.group = t.string("group", "all");
  const std::string kind = t.choice("model", {"linear_elastic", "mohr_coulomb", "sanisand"});
  if (kind == "mohr_coulomb") {
    m.model = material::MohrCoulombParams::make(
        t.real("bulk_mpa", Range::positive()) * 1e6, t.real("shear_mpa", Range::positive()) * 1e6,
        t.real("friction_deg", Range::open(0, 90)), t.real("dilation_deg", Range::half_open(0, 90), 0.0),
        t.real("cohesion_kpa", Range::non_negative(), 0.0) * 1e3, t.real("tensile_strength_kpa", Range::any(), -1.0) * 1e3);
  } else if (kind == "linear_elastic") {
    if (t.has("young_mpa")) {
      m.model = material::LinearElasticParams::from_young(t.real("young_mpa", Range::positive()) * 1e6,
                                                          t.real("poisson", Range::half_open(-1.0, 0.5)));
    } else {
      m.model = material::LinearElasticParams::from_moduli(t.real("bulk_mpa", Range::positive()) * 1e6,
                                                           t.real("shear_mpa", Range::positive()) * 1e6);
    }
  } else {
    material::SanisandSwitches switches;
    if (t.has("sf")) switches.sf = t.boolean("sf");
    if (t.has("overshooting")) switches.overshooting = t.boolean("overshooting");
    m.model = material::sanisand_from_table(t.string("preset", "ottawa-f65"), {}, switches);
  }
  m.density = t.real("density", Range::positive());
  m.void_ratio = t.real("void_ratio", Range::positive());
  m.permeability = t.optional_real("permeability_m_s", Range::positive());
  m.assign = t.boolean("assign", true);
  t.finish();
  return m;
}

struct MotionEntry {
  std::string name;
  TimeSeries acceleration;  ///< processed, m/s²
  std::shared_ptr<TimeSeries> velocity;
};

MotionEntry read_motion(TableReader t, const std::filesystem::path& case_dir) {
  (void)case_dir;
  MotionEntry m;
  m.name = t.string("name");
  const std::string kind = t.choice("kind", {"ramped_sine", "csv", "velocity_pulse"});
  TimeSeries acc;
  if (kind == "velocity_pulse") {
    // v(t) = v₀ sin²(πt/T) for t < T: a smooth single pulse for wave-propagation checks.
    const double v0 = t.real("amplitude_m_s", Range::any());
    const double duration = t.real("duration_s", Range::positive());
    const double dt = t.real("dt", Range::positive(), duration / 1000);
    auto velocity = std::make_shared<TimeSeries>();
    for (double time = 0; time <= 2 * duration + 0.5 * dt; time += dt) {
      velocity->time.push_back(time);
      velocity->value.push_back(time < duration ? v0 * std::pow(std::sin(std::numbers::pi * time / duration), 2) : 0.0);
    }
    m.velocity = velocity;
    for (std::size_t i = 0; i < velocity->time.size(); ++i) {
      const double time = velocity->time[i];
      m.acceleration.time.push_back(time);
      m.acceleration.value.push_back(time < duration ? v0 * std::numbers::pi / duration * std::sin(2 * std::numbers::pi * time / duration) : 0.0);
    }
    t.finish();
    return m;
  }
  if (kind == "ramped_sine") {
    RampedSine s;
    s.amplitude = t.real("amplitude_g", Range::any()) * kGravityUnits;
    s.frequency = t.real("frequency_hz", Range::positive());
    s.cycles = t.real("cycles", Range::positive());
    s.ramp_cycles = t.real("ramp_cycles", Range::non_negative(), std::min(4.0, s.cycles / 2));
    s.dt = t.real("dt", Range::positive(), 0.001);
    acc = ramped_sine(s);
  } else {
    const std::string units = t.choice("units", {"g", "m/s2"}, "g");
    acc = read_motion_csv(t.path("file"), t.table_path() + ".file", units == "g" ? kGravityUnits : 1.0);
  }
  const double cutoff = t.real("low_pass_hz", Range::non_negative(), 25.0);
  if (cutoff > 0) acc = low_pass(acc, cutoff);
  if (t.boolean("baseline", true)) acc = baseline_correct(acc);
  t.finish();
  m.acceleration = acc;
  m.velocity = std::make_shared<TimeSeries>(integrate(acc));
  return m;
}

enum class RecorderKind { node, zone };

struct Recorder {
  std::string name;
  RecorderKind kind = RecorderKind::node;
  int index = 0;
};

const std::vector<std::string> kNodeColumns = {"ux_m", "uz_m", "vx_m_s", "vz_m_s", "ax_g", "az_g", "u_kpa", "du_kpa", "ru"};
const std::vector<std::string> kZoneColumns = {"sxx_kpa", "szz_kpa", "syy_kpa", "txz_kpa", "p_kpa", "q_kpa",
                                               "gamma_xz", "eps_v", "e", "u_kpa", "l"};

void sample(const Model& model, const Recorder& r, std::vector<double>& row) {
  if (r.kind == RecorderKind::node) {
    const int n = r.index;
    const auto d = model.displacement(n), v = model.velocity(n), a = model.acceleration(n);
    for (double x : {d[0], d[1], v[0], v[1], a[0] / kGravityUnits, a[1] / kGravityUnits, model.pore_pressure(n) / 1e3,
                     model.excess_pore_pressure(n) / 1e3, model.pore_pressure_ratio(n)}) {
      row.push_back(x);
    }
    return;
  }
  const int z = r.index;
  const Sym3 s = model.effective_stress(z);
  double l = 0.0;
  int count = 0;
  for (int t = 0; t < 4; ++t) {
    if (auto value = material::state_variable(model.zone_model(z), model.triangle_state(z, t), "l")) {
      l += *value;
      ++count;
    }
  }
  for (double x : {s(0, 0) / 1e3, s(2, 2) / 1e3, s(1, 1) / 1e3, s(0, 2) / 1e3, tensor::mean(s) / 1e3,
                   tensor::von_mises(s) / 1e3, model.shear_strain(z), model.volumetric_strain(z), model.zone_void_ratio(z),
                   model.zone_pore_pressure(z) / 1e3, count > 0 ? l / count : 0.0}) {
    row.push_back(x);
  }
}

void write_vtk(const Model& model, const std::filesystem::path& path) {
  io::VtkUnstructuredGrid vtk;
  const Grid& g = model.grid();
  std::vector<Vec3> disp, vel;
  std::vector<double> u, ru;
  for (int n = 0; n < model.node_count(); ++n) {
    // VTK is 3D: x along the dip, y up (the solver's z), so ParaView's default view fits.
    vtk.points.push_back(Vec3(g.nodes[n].x, g.nodes[n].z, 0.0));
    disp.push_back(Vec3(model.displacement(n)[0], model.displacement(n)[1], 0.0));
    vel.push_back(Vec3(model.velocity(n)[0], model.velocity(n)[1], 0.0));
    u.push_back(model.pore_pressure(n));
    ru.push_back(model.pore_pressure_ratio(n));
  }
  std::vector<Sym3> stress;
  std::vector<double> p, l;
  for (int z = 0; z < model.zone_count(); ++z) {
    const auto& c = g.zones[z];
    vtk.add_cell(io::VtkCellType::quad, {c[0], c[1], c[2], c[3]});
    stress.push_back(model.effective_stress(z));
    p.push_back(tensor::mean(stress.back()));
    double lz = 0;
    for (int t = 0; t < 4; ++t) lz += 0.25 * material::state_variable(model.zone_model(z), model.triangle_state(z, t), "l").value_or(0.0);
    l.push_back(lz);
  }
  vtk.add_point_vector("displacement_m", disp);
  vtk.add_point_vector("velocity_m_per_s", vel);
  vtk.add_point_scalar("pore_pressure_pa", u);
  vtk.add_point_scalar("ru", ru);
  vtk.add_cell_tensor("effective_stress_pa_compression_positive", stress);
  vtk.add_cell_scalar("p_pa", p);
  vtk.add_cell_scalar("l", l);
  vtk.write(path);
}

Axis read_axis(TableReader& t) { return t.choice("axis", {"x", "z"}) == "x" ? Axis::x : Axis::z; }

struct Series {
  std::vector<double> time;
  std::vector<std::vector<double>> rows;
};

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

struct VelocityBc {
  std::string group;
  Axis axis = Axis::x;
  std::string motion;
  double scale = 1.0;
  std::optional<double> start;
};

struct StageConfig {
  std::string name;
  bool dynamic = false;
  std::string activate, deactivate, switch_material, drained_group;
  std::vector<std::pair<std::string, std::string>> fixes;  ///< (group, "x" | "z" | "both")
  std::vector<std::pair<std::string, Axis>> frees;
  std::vector<VelocityBc> velocities;
  std::vector<std::pair<std::string, double>> permeabilities;
  struct CompliantBase {
    std::string group, motion;
    double density, vs, vp;
  };
  std::optional<CompliantBase> compliant_base;
  std::optional<std::string> pressure_kind;
  std::string pressure_group = "surface";
  double pressure_value = 0.0;
  bool hydrostatic = false, reset_displacements = false, reference = false;
  std::optional<bool> flow;
  int mode_number = 0;
  double mode_amplitude = 0.0;
  StaticOptions statics;
  DynamicOptions dynamics;
  double duration = 0.0;
  double record_interval = 0.0;
};

StageConfig read_stage(TableReader st, const std::map<std::string, MaterialEntry>& materials,
                       const std::map<std::string, MotionEntry>& motions, bool fluid_on) {
  StageConfig sc;
  sc.name = st.string("name", st.table_path());
  sc.dynamic = st.choice("mode", {"static", "dynamic"}) == "dynamic";
  sc.activate = st.string("activate", "");
  sc.deactivate = st.string("deactivate", "");
  sc.switch_material = st.string("switch_material", "");
  if (!sc.switch_material.empty() && !materials.contains(sc.switch_material)) {
    throw input_error(fmt::format("no [[material]] named '{}'", sc.switch_material), st.context("switch_material"));
  }
  for (TableReader t : st.tables("fix")) {
    sc.fixes.emplace_back(t.string("group"), t.choice("axis", {"x", "z", "both"}));
    t.finish();
  }
  for (TableReader t : st.tables("free")) {
    sc.frees.emplace_back(t.string("group"), read_axis(t));
    t.finish();
  }
  for (TableReader t : st.tables("velocity")) {
    VelocityBc v;
    v.group = t.string("group");
    v.axis = read_axis(t);
    v.motion = t.string("motion");
    v.scale = t.real("scale", Range::any(), 1.0);
    v.start = t.optional_real("start_s", Range::any());
    if (!motions.contains(v.motion)) throw input_error(fmt::format("no [[motion]] named '{}'", v.motion), t.context("motion"));
    t.finish();
    sc.velocities.push_back(v);
  }
  for (TableReader t : st.tables("permeability")) {
    const std::string group = t.string("group", "all");
    const double k = t.real("value_m_s", Range::any());
    if (!(k > 0)) {
      ErrorContext context = t.context("value_m_s");
      context.value = fmt::format("{}", k);
      context.allowed = "> 0 m/s";
      throw input_error("permeability must be positive", context);
    }
    t.finish();
    sc.permeabilities.emplace_back(group, k);
  }
  if (auto t = st.optional_table("compliant_base")) {
    StageConfig::CompliantBase b;
    b.group = t->string("group", "base");
    b.motion = t->string("motion");
    b.density = t->real("density", Range::positive());
    b.vs = t->real("vs_m_s", Range::positive());
    b.vp = t->real("vp_m_s", Range::positive());
    if (!motions.contains(b.motion)) throw input_error(fmt::format("no [[motion]] named '{}'", b.motion), t->context("motion"));
    t->finish();
    sc.compliant_base = b;
  }
  if (auto t = st.optional_table("pressure")) {
    sc.pressure_group = t->string("group", "surface");
    sc.pressure_kind = t->choice("kind", {"water", "uniform", "none"});
    if (*sc.pressure_kind == "uniform") sc.pressure_value = t->real("value_kpa", Range::any()) * 1e3;
    t->finish();
  }
  sc.drained_group = st.string("drained_group", "");
  if (!sc.drained_group.empty() && !fluid_on) throw input_error("drained_group needs [fluid] enabled", st.context("drained_group"));
  sc.hydrostatic = st.boolean("hydrostatic", false);
  if (st.has("flow")) sc.flow = st.boolean("flow");
  sc.reset_displacements = st.boolean("reset_displacements", false);
  sc.reference = st.boolean("reference", false);
  if (sc.dynamic) {
    sc.duration = st.real("duration_s", Range::positive());
    sc.dynamics.safety_factor = st.real("safety_factor", Range::open(0, 1), 0.8);
    sc.dynamics.timestep = st.real("timestep_s", Range::non_negative(), 0.0);
    sc.dynamics.rayleigh_xi = st.real("rayleigh_xi", Range::half_open(0, 1), 0.0);
    sc.dynamics.rayleigh_frequency = st.real("rayleigh_f_hz", Range::positive(), 1.0);
    sc.dynamics.local_damping = st.real("local_damping", Range::half_open(0, 1), 0.0);
    sc.record_interval = st.real("record_interval_s", Range::non_negative(), 0.0);
    sc.mode_number = static_cast<int>(st.integer("initial_velocity_mode", 0, 20, 0));
    sc.mode_amplitude = st.real("initial_velocity_m_s", Range::any(), 0.0);
  } else {
    sc.statics.ratio_limit = st.real("ratio_limit", Range::positive(), 1e-6);
    sc.statics.max_steps = st.integer("max_steps", 1, 1000000000, 200000);
    sc.statics.local_damping = st.real("local_damping", Range::half_open(0, 1), 0.8);
  }
  st.finish();
  return sc;
}

}  // namespace

SlopeRunResult run_slope_case(TableReader& root, const std::filesystem::path& out_dir, bool quiet) {
  SlopeRunResult result;
  Grid grid = read_mesh(root);

  std::vector<Recorder> recorders;
  for (TableReader t : root.tables("recorder")) {
    Recorder r;
    r.name = t.string("name");
    r.kind = t.choice("at", {"node", "zone"}, "node") == "node" ? RecorderKind::node : RecorderKind::zone;
    const Point2 p{t.real("x", Range::any()), t.real("z", Range::any())};
    r.index = r.kind == RecorderKind::node ? grid.nearest_node(p) : grid.nearest_zone(p);
    if (r.kind == RecorderKind::node) grid.node_groups["recorder." + r.name] = {r.index};
    t.finish();
    recorders.push_back(r);
  }
  for (TableReader t : root.tables("node_group")) {
    const std::string name = t.string("name");
    const Point2 lo{t.real("x_min", Range::any()), t.real("z_min", Range::any())};
    const Point2 hi{t.real("x_max", Range::any()), t.real("z_max", Range::any())};
    t.finish();
    grid.add_node_group_in_box(name, lo, hi);
    if (grid.node_groups[name].empty()) {
      throw input_error(fmt::format("node group '{}' contains no node", name), t.context("name"));
    }
  }
  Model model(std::move(grid));
  const double model_gravity = root.real("gravity", Range::non_negative(), 9.81);
  model.set_gravity(model_gravity);

  std::map<std::string, MaterialEntry> materials;
  for (TableReader t : root.tables("material", true)) {
    MaterialEntry m = read_material(t);
    if (m.assign) {
      model.set_material(m.group, m.model, m.void_ratio);
      model.set_density(m.group, m.density);
      if (m.permeability) model.set_permeability(m.group, *m.permeability);
    }
    materials[m.name] = std::move(m);
  }

  FluidProperties fluid;
  double water_level = 0.0;
  bool fluid_on = false;
  long long fluid_from_stage = 0;  // dry construction stages come first in a submerged slope
  if (auto t = root.optional_table("fluid")) {
    fluid_on = t->boolean("enabled", true);
    fluid.water_bulk_modulus = t->real("water_bulk_modulus_kpa", Range::positive(), 2.2e6) * 1e3;
    fluid.water_unit_weight = t->real("water_unit_weight_kn_m3", Range::positive(), 9.81) * 1e3;
    water_level = t->real("water_level", Range::any());
    fluid_from_stage = t->integer("from_stage", 0, 100000, 0);
    t->finish();
  }
  const double gravity = model_gravity;
  const auto hydrostatic = [&](Point2 p) { return std::max(0.0, fluid.water_density() * gravity * (water_level - p.z)); };

  std::map<std::string, MotionEntry> motions;
  for (TableReader t : root.tables("motion")) {
    MotionEntry m = read_motion(t, {});
    motions[m.name] = std::move(m);
  }
  double vtk_interval = 0.0;
  std::vector<double> periods;
  if (auto t = root.optional_table("output")) {
    vtk_interval = t->real("vtk_interval_s", Range::non_negative(), 0.0);
    periods = t->reals("spectrum_periods_s", Range::positive(), {});
    t->finish();
  }
  if (periods.empty()) {
    for (int i = 0; i <= 40; ++i) periods.push_back(0.02 * std::pow(200.0, i / 40.0));
  }
  auto stage_tables = root.tables("stage", true);

  // Every stage is read before any runs, so a bad key fails before a long run.
  std::vector<StageConfig> stages;
  for (TableReader st : stage_tables) stages.push_back(read_stage(st, materials, motions, fluid_on));
  root.finish();
  std::vector<std::string> columns = {"time_s", "stage"};
  for (const Recorder& r : recorders) {
    for (const auto& c : r.kind == RecorderKind::node ? kNodeColumns : kZoneColumns) columns.push_back(r.name + "." + c);
  }
  io::CsvWriter history(out_dir / "history.csv", columns);
  io::PvdCollection pvd(out_dir / "grid.pvd");
  Series series;
  std::vector<double> row;
  const auto record = [&](int stage_index) {
    row.clear();
    row.push_back(model.time());
    row.push_back(stage_index);
    for (const Recorder& r : recorders) sample(model, r, row);
    history.row(row);
    series.time.push_back(model.time());
    series.rows.push_back(row);
  };
  int snapshots = 0;
  const auto snapshot = [&] {
    const auto file = out_dir / fmt::format("grid_{:04d}.vtu", snapshots++);
    write_vtk(model, file);
    pvd.add(model.time(), file);
  };
  const auto finalize = [&] { history.finalize(); };

  std::size_t dynamic_rows_begin = 0;
  try {
    for (std::size_t si = 0; si < stages.size(); ++si) {
      const StageConfig& sc = stages[si];
      const std::string prefix = fmt::format("stage.{}.", si);
      model.set_stage_name(sc.name);
      if (!sc.deactivate.empty()) model.set_active(sc.deactivate, false);
      if (!sc.activate.empty()) model.set_active(sc.activate, true);
      if (fluid_on && fluid_from_stage == static_cast<long long>(si)) {
        model.enable_fluid(fluid);
        model.initialize_hydrostatic(water_level);
      }
      if (!sc.switch_material.empty()) {
        const MaterialEntry& m = materials.at(sc.switch_material);
        model.switch_material(m.group, m.model, m.void_ratio);
        model.set_density(m.group, m.density);
        if (m.permeability) model.set_permeability(m.group, *m.permeability);
      }
      for (const auto& [group, axis] : sc.fixes) {
        if (axis != "z") model.fix(group, Axis::x);
        if (axis != "x") model.fix(group, Axis::z);
      }
      for (const auto& [group, axis] : sc.frees) {
        model.free(group, axis);
        model.clear_prescribed_velocity(group, axis);
      }
      for (const VelocityBc& v : sc.velocities) {
        const MotionEntry& m = motions.at(v.motion);
        const double start = v.start.value_or(model.time());
        auto shifted = std::make_shared<TimeSeries>(*m.velocity);
        for (double& time : shifted->time) time += start;
        model.prescribe_velocity(v.group, v.axis, shifted, v.scale);
        // The applied input, on the model's clock.
        io::CsvWriter applied(out_dir / fmt::format("motion_{}.csv", v.motion), {"time_s", "acc_g", "vel_m_s"});
        for (std::size_t i = 0; i < m.acceleration.time.size(); ++i) {
          applied.row({start + m.acceleration.time[i], m.acceleration.value[i] / kGravityUnits, m.velocity->at(m.acceleration.time[i])});
        }
        applied.finalize();
      }
      for (const auto& [group, k] : sc.permeabilities) model.set_permeability(group, k);
      if (sc.compliant_base) {
        const auto& b = *sc.compliant_base;
        // The record is the outcrop motion; the upgoing wave is half of it.
        auto upgoing = std::make_shared<TimeSeries>(*motions.at(b.motion).velocity);
        for (double& time : upgoing->time) time += model.time();
        for (double& v : upgoing->value) v *= 0.5;
        model.set_compliant_base(b.group, b.density, b.vs, b.vp, upgoing);
      }
      if (sc.pressure_kind) {
        model.clear_normal_pressure();
        const double value = sc.pressure_value;
        if (*sc.pressure_kind == "water") model.set_normal_pressure(sc.pressure_group, hydrostatic);
        if (*sc.pressure_kind == "uniform") model.set_normal_pressure(sc.pressure_group, [value](Point2) { return value; });
      }
      if (!sc.drained_group.empty()) model.fix_pore_pressure(sc.drained_group, hydrostatic);
      if (sc.hydrostatic) model.initialize_hydrostatic(water_level);
      if (sc.flow) model.set_flow(*sc.flow);
      if (sc.reset_displacements) model.reset_displacements();

      if (!sc.dynamic) {
        const StaticResult r = model.solve_static(sc.statics);
        if (!quiet) {
          std::printf("stage %zu '%s' (static): %s after %ld steps, unbalanced-force ratio %.3g\n", si, sc.name.c_str(),
                      r.converged ? "converged" : "NOT converged", r.steps, r.ratio);
        }
        result.quantities[prefix + "steps"] = static_cast<double>(r.steps);
        result.quantities[prefix + "ratio"] = r.ratio;
        if (r.converged) result.quantities[prefix + "converged"] = 1.0;
        if (sc.reference) model.set_reference_state();
        record(static_cast<int>(si));
        snapshot();
        if (r.interrupted) {
          result.interrupted = true;
          break;
        }
      } else {
        if (sc.reference) model.set_reference_state();
        const TimestepInfo info = model.timestep_info(sc.dynamics);
        model.prepare_dynamic(sc.dynamics);
        if (sc.mode_number > 0) {
          // Initial velocity in a mode shape of a fixed-base column: sin((2k−1)πz/2H).
          double top = -1e300, base = 1e300;
          for (const Point2& p : model.grid().nodes) {
            top = std::max(top, p.z);
            base = std::min(base, p.z);
          }
          for (int n = 0; n < model.node_count(); ++n) {
            const double zeta = (model.grid().nodes[n].z - base) / (top - base);
            model.set_velocity(n, {sc.mode_amplitude * std::sin((2 * sc.mode_number - 1) * std::numbers::pi * zeta / 2), 0.0});
          }
        }
        if (!quiet) {
          std::printf("stage %zu '%s' (dynamic): dt = %.4g s = safety %.2f x min(mechanical %.4g s [K_w/n included when "
                      "coupled], skeleton %.4g s x Rayleigh factor %.3f, fluid diffusion %.4g s); %.0f steps\n",
                      si, sc.name.c_str(), model.timestep(), sc.dynamics.safety_factor, info.mechanical, info.skeleton,
                      info.rayleigh_factor, info.fluid, std::ceil(sc.duration / model.timestep()));
        }
        result.quantities[prefix + "timestep_s"] = model.timestep();
        dynamic_rows_begin = series.rows.size();
        record(static_cast<int>(si));
        const double start = model.time();
        const long count = static_cast<long>(std::ceil(sc.duration / model.timestep() - 1e-9));
        double next_record = start + sc.record_interval;
        double next_vtk = vtk_interval > 0 ? start + vtk_interval : 1e300;
        Progress progress(fmt::format("stage {} {}", si, sc.name), sc.duration, "s", {.quiet = quiet});
        for (long i = 0; i < count; ++i) {
          if (cancel::requested()) {
            result.interrupted = true;
            break;
          }
          model.dynamic_step();
          if (model.time() >= next_record - 1e-12 || i + 1 == count) {
            record(static_cast<int>(si));
            next_record += sc.record_interval;
          }
          if (model.time() >= next_vtk) {
            snapshot();
            next_vtk += vtk_interval;
          }
          progress.update(model.time() - start);
        }
        progress.finish(result.interrupted ? "interrupted" : "done");
        snapshot();
        result.quantities[prefix + "steps"] = static_cast<double>(count);
        if (result.interrupted) break;
      }
      // End-of-stage values of every recorder column.
      for (std::size_t c = 2; c < columns.size(); ++c) result.quantities[prefix + columns[c]] = series.rows.back()[c];
    }
  } catch (...) {
    finalize();
    throw;
  }
  finalize();

  // Whole-run statistics of every column, over the last dynamic stage for time-based ones.
  if (!series.rows.empty()) {
    for (std::size_t c = 2; c < columns.size(); ++c) {
      double mx = -1e300, mn = 1e300, absmax = -1, at = 0;
      std::vector<double> time, values;
      for (std::size_t i = dynamic_rows_begin; i < series.rows.size(); ++i) {
        const double v = series.rows[i][c];
        mx = std::max(mx, v);
        mn = std::min(mn, v);
        if (std::abs(v) > absmax) {
          absmax = std::abs(v);
          at = series.time[i];
        }
        time.push_back(series.time[i]);
        values.push_back(v);
      }
      result.quantities[columns[c] + ".final"] = series.rows.back()[c];
      result.quantities[columns[c] + ".max"] = mx;
      result.quantities[columns[c] + ".min"] = mn;
      result.quantities[columns[c] + ".absmax"] = absmax;
      result.quantities[columns[c] + ".time_of_absmax"] = at;
      const double f = zero_crossing_frequency(time, values);
      if (std::isfinite(f)) result.quantities[columns[c] + ".zero_crossing_frequency_hz"] = f;
    }
    // 5 %-damped spectra of the node recorders' horizontal accelerations.
    std::vector<std::string> spectrum_columns = {"period_s"};
    std::vector<std::vector<double>> spectra;
    for (std::size_t c = 2; c < columns.size(); ++c) {
      if (!columns[c].ends_with(".ax_g")) continue;
      TimeSeries a;
      for (std::size_t i = dynamic_rows_begin; i < series.rows.size(); ++i) {
        if (!a.time.empty() && !(series.time[i] > a.time.back())) continue;
        a.time.push_back(series.time[i]);
        a.value.push_back(series.rows[i][c]);
      }
      if (a.time.size() < 3) continue;
      spectrum_columns.push_back(columns[c].substr(0, columns[c].size() - 5) + ".sa_g");
      spectra.push_back(response_spectrum(a, periods, 0.05));
    }
    if (!spectra.empty()) {
      io::CsvWriter out(out_dir / "spectra.csv", spectrum_columns);
      for (std::size_t i = 0; i < periods.size(); ++i) {
        std::vector<double> r = {periods[i]};
        for (const auto& s : spectra) r.push_back(s[i]);
        out.row(r);
      }
      out.finalize();
    }
  }
  return result;
}

}  // namespace liquefy::continuum
