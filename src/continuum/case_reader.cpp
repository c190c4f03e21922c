#include "continuum/case_reader.hpp"

#include <array>
#include <string_view>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace liquefy::continuum {

using io::Range;
using io::TableReader;

namespace {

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

/// Height of the ground surface (the "surface" node group) at x, linear between its nodes.
double surface_height(const Grid& grid, double x) {
  std::vector<Point2> surface;
  for (int n : grid.node_group("surface")) surface.push_back(grid.nodes[n]);
  std::sort(surface.begin(), surface.end(), [](Point2 a, Point2 b) { return a.x < b.x; });
  Polyline line;
  for (const Point2& p : surface) {
    if (line.vertices.empty() || p.x > line.vertices.back().x) line.vertices.push_back(p);
  }
  return line.at(x);
}

Axis read_axis(TableReader& t) {
  return t.choice("axis", {"x", "z"}) == "x" ? Axis::x : Axis::z;
}

StageConfig read_stage(TableReader st, const std::map<std::string, MaterialEntry>& materials,
                       const std::map<std::string, MotionEntry>& motions, bool fluid_on) {
  StageConfig sc;
  sc.name = st.string("name", st.table_path());
  sc.dynamic = st.choice("mode", {"static", "dynamic"}) == "dynamic";
  sc.activate = st.string("activate", "");
  sc.deactivate = st.string("deactivate", "");
  sc.switch_material = st.string("switch_material", "");
  if (!sc.switch_material.empty() && !materials.contains(sc.switch_material)) {
    throw input_error(fmt::format("no [[material]] named '{}'", sc.switch_material),
                      st.context("switch_material"));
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
    if (!motions.contains(v.motion))
      throw input_error(fmt::format("no [[motion]] named '{}'", v.motion), t.context("motion"));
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
    if (!motions.contains(b.motion))
      throw input_error(fmt::format("no [[motion]] named '{}'", b.motion), t->context("motion"));
    t->finish();
    sc.compliant_base = b;
  }
  if (auto t = st.optional_table("pressure")) {
    sc.pressure_group = t->string("group", "surface");
    sc.pressure_kind = t->choice("kind", {"water", "uniform", "none"});
    if (*sc.pressure_kind == "uniform")
      sc.pressure_value = t->real("value_kpa", Range::any()) * 1e3;
    t->finish();
  }
  sc.drained_group = st.string("drained_group", "");
  if (!sc.drained_group.empty() && !fluid_on)
    throw input_error("drained_group needs [fluid] enabled", st.context("drained_group"));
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

namespace {
// Keys of a [[material]] entry the continuum reads itself; the model's keys (model, preset,
// elastic constants, parameters) go through the material library's reader.
constexpr std::array<std::string_view, 7> kMaterialEntryKeys{
    "name", "group", "density", "void_ratio", "permeability_m_s", "assign", "initial_stress_kpa"};
}  // namespace

MaterialEntry read_material(TableReader t, const material::IntegrationOptions& integration) {
  MaterialEntry m;
  m.spec = material::read_material(t, std::nullopt, kMaterialEntryKeys);
  m.spec.integration = integration;
  m.model = m.spec.model;
  m.name = t.string("name");
  m.group = t.string("group", "all");
  m.density = t.real("density", Range::positive());
  m.void_ratio = t.real("void_ratio", Range::positive());
  m.permeability = t.optional_real("permeability_m_s", Range::positive());
  m.assign = t.boolean("assign", true);
  if (t.has("initial_stress_kpa")) {
    // A homogeneous start (single-zone element tests against the laboratory); a field that
    // varies in space comes from a static stage instead.
    const std::vector<double> s = t.reals("initial_stress_kpa", Range::any());
    if (s.size() != 3) {
      throw input_error("expected [xx, yy, zz] (effective, compression positive, kPa)",
                        t.context("initial_stress_kpa"));
    }
    for (int i = 0; i < 3; ++i) m.initial_stress(i, i) = s[static_cast<std::size_t>(i)] * 1e3;
  }
  t.finish();
  return m;
}

MotionEntry read_motion(TableReader t) {
  MotionEntry m;
  m.name = t.string("name");
  const std::string kind =
      t.choice("kind", {"ramped_sine", "csv", "velocity_pulse", "velocity_table"});
  TimeSeries acc;
  if (kind == "velocity_table") {
    // Piecewise-linear velocity given directly (constant-rate element tests on a zone): no
    // filtering or baseline correction, which would bend a constant rate.
    const std::vector<double> time = t.reals("time_s", Range::non_negative());
    const std::vector<double> value = t.reals("velocity_m_s", Range::any());
    if (time.size() < 2 || time.size() != value.size()) {
      throw input_error("time_s and velocity_m_s need the same length, at least 2",
                        t.context("velocity_m_s"));
    }
    for (std::size_t i = 1; i < time.size(); ++i) {
      if (!(time[i] > time[i - 1]))
        throw input_error("time_s must increase strictly", t.context("time_s"));
    }
    m.velocity = std::make_shared<TimeSeries>();
    m.velocity->time = time;
    m.velocity->value = value;
    for (std::size_t i = 0; i < time.size(); ++i) {
      const std::size_t a = i == 0 ? 0 : i - 1;
      const std::size_t b = i == 0 ? 1 : i;
      m.acceleration.time.push_back(time[i]);
      m.acceleration.value.push_back((value[b] - value[a]) / (time[b] - time[a]));
    }
    t.finish();
    return m;
  }
  if (kind == "velocity_pulse") {
    // v(t) = v₀ sin²(πt/T) for t < T: a smooth single pulse for wave-propagation checks.
    const double v0 = t.real("amplitude_m_s", Range::any());
    const double duration = t.real("duration_s", Range::positive());
    const double dt = t.real("dt", Range::positive(), duration / 1000);
    auto velocity = std::make_shared<TimeSeries>();
    for (double time = 0; time <= 2 * duration + 0.5 * dt; time += dt) {
      velocity->time.push_back(time);
      velocity->value.push_back(
          time < duration ? v0 * std::pow(std::sin(std::numbers::pi * time / duration), 2) : 0.0);
    }
    m.velocity = velocity;
    for (std::size_t i = 0; i < velocity->time.size(); ++i) {
      const double time = velocity->time[i];
      m.acceleration.time.push_back(time);
      m.acceleration.value.push_back(time < duration
                                         ? v0 * std::numbers::pi / duration *
                                               std::sin(2 * std::numbers::pi * time / duration)
                                         : 0.0);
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
    // A recorded accelerogram, e.g. the achieved base motion of a centrifuge test: model-scale
    // records become prototype scale with time_scale = N and scale = 1/N (N g of spin).
    const std::string units = t.choice("units", {"g", "m/s2"}, "g");
    const double scale = t.real("scale", Range::any(), 1.0);
    const double time_scale = t.real("time_scale", Range::positive(), 1.0);
    acc = read_motion_csv(t.path("file"), t.table_path() + ".file",
                          scale * (units == "g" ? kGravityUnits : 1.0));
    for (double& time : acc.time) time *= time_scale;
    // The filter needs a uniform step: a record with an uneven one is resampled (linear) at
    // its median step, or at `dt`.
    std::vector<double> steps;
    for (std::size_t i = 1; i < acc.time.size(); ++i)
      steps.push_back(acc.time[i] - acc.time[i - 1]);
    if (!steps.empty()) {
      std::vector<double> sorted = steps;
      std::nth_element(sorted.begin(),
                       sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2),
                       sorted.end());
      const double median = sorted[sorted.size() / 2];
      const double dt = t.real("dt", Range::positive(), median);
      const bool uneven = std::any_of(steps.begin(), steps.end(),
                                      [&](double h) { return std::abs(h - dt) > 1e-6 * dt; });
      if (uneven) acc = resample(acc, dt);
    }
  }
  const double cutoff = t.real("low_pass_hz", Range::non_negative(), 25.0);
  if (cutoff > 0) acc = low_pass(acc, cutoff);
  if (t.boolean("baseline", true)) acc = baseline_correct(acc);
  t.finish();
  m.acceleration = acc;
  m.velocity = std::make_shared<TimeSeries>(integrate(acc));
  return m;
}

CaseConfig read_case(TableReader& root) {
  CaseConfig config;
  config.grid = read_mesh(root);
  Grid& grid = config.grid;

  for (TableReader t : root.tables("recorder")) {
    Recorder r;
    r.name = t.string("name");
    const std::string at = t.choice("at", {"node", "zone", "group"}, "node");
    r.kind = at == "node"   ? RecorderKind::node
             : at == "zone" ? RecorderKind::zone
                            : RecorderKind::group;
    if (r.kind == RecorderKind::group) {
      r.group = t.string("group");
      r.state_context = t.context("group");
      t.finish();
      config.recorders.push_back(r);
      continue;
    }
    // A point by its height z or by its depth below the ground surface at x (the sensors of a
    // centrifuge model are placed by depth).
    Point2 p{t.real("x", Range::any()), 0.0};
    if (t.has("depth")) {
      if (t.has("z")) throw input_error("give either z or depth, not both", t.context("depth"));
      p.z = surface_height(grid, p.x) - t.real("depth", Range::any());
    } else {
      p.z = t.real("z", Range::any());
    }
    r.index = r.kind == RecorderKind::node ? grid.nearest_node(p) : grid.nearest_zone(p);
    if (r.kind == RecorderKind::node) grid.node_groups["recorder." + r.name] = {r.index};
    if (r.kind == RecorderKind::zone) {
      r.state_context = t.context("state");
      // Names separated by commas or spaces ("psi, alpha_xx"): the case reader has no
      // string arrays.
      std::string list = t.string("state", "");
      std::replace(list.begin(), list.end(), ',', ' ');
      std::istringstream names(list);
      for (std::string name; names >> name;) r.state.push_back(name);
    }
    t.finish();
    config.recorders.push_back(r);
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
  for (const Recorder& r : config.recorders) {
    if (r.kind == RecorderKind::group && !grid.node_groups.contains(r.group)) {
      throw input_error(fmt::format("recorder '{}': no node group '{}'", r.name, r.group),
                        r.state_context);
    }
  }
  if (auto t = root.optional_table("solver")) {
    // "variables": internal variables per zone, stresses per triangle (FLAC's zone models, the
    // source's A.3.4); "zone": the whole state averaged over the zone after each update;
    // "triangles": per-triangle states.
    // The per-triangle stresses get the overlay mean-stress averaging unless
    // pressure_averaging = false.
    const std::string mode =
        t->choice("zone_state", {"variables", "zone", "triangles"}, "variables");
    config.zone_state = mode == "zone"        ? ZoneStateMode::zone
                        : mode == "triangles" ? ZoneStateMode::triangles
                                              : ZoneStateMode::variables;
    config.pressure_averaging = t->boolean("pressure_averaging", true);
    t->finish();
  }
  config.gravity = root.real("gravity", Range::non_negative(), 9.81);

  for (TableReader t : root.tables("material", true)) {
    MaterialEntry m = read_material(t, config.integration);
    // An unknown zone group is an input error listing the known ones.
    if (m.assign) (void)grid.zone_group(m.group);
    config.materials.push_back(m);
    config.materials_by_name[m.name] = std::move(m);
  }
  {
    // One set of options for every zone: the library's defaults, the materials' recommended
    // ones (a preset's low-stress cut-off), then the case's [integration] keys.
    std::vector<const material::MaterialSpec*> specs;
    for (const MaterialEntry& m : config.materials) specs.push_back(&m.spec);
    material::ResolvedIntegration resolved = material::resolve_integration(
        root.optional_table("integration"), specs, root.context("material"));
    config.integration = resolved.options;
    for (MaterialEntry& m : config.materials) {
      m.spec.integration = resolved.options;
      m.spec.integration_sources = resolved.sources;
    }
    for (auto& [name, m] : config.materials_by_name) {
      m.spec.integration = resolved.options;
      m.spec.integration_sources = resolved.sources;
    }
  }
  // A state column must name a variable of at least one of the case's materials.
  for (const Recorder& r : config.recorders) {
    for (const std::string& name : r.state) {
      std::string known;
      bool found = false;
      for (const auto& [material_name, m] : config.materials_by_name) {
        for (const auto& info : material::state_variables(m.model)) {
          found = found || info.name == name;
          if (known.find(fmt::format(" {} ", info.name)) == std::string::npos)
            known += fmt::format(" {} ", info.name);
        }
      }
      if (!found) {
        ErrorContext context = r.state_context;
        context.value = name;
        context.allowed = "a state variable of the case's materials:" + known;
        throw input_error(
            fmt::format("recorder '{}': no material of the case has a state variable '{}'", r.name,
                        name),
            context);
      }
    }
  }

  if (auto t = root.optional_table("fluid")) {
    FluidConfig& fluid = config.fluid;
    fluid.on = t->boolean("enabled", true);
    fluid.properties.water_bulk_modulus =
        t->real("water_bulk_modulus_kpa", Range::positive(), 2.2e6) * 1e3;
    fluid.properties.water_unit_weight =
        t->real("water_unit_weight_kn_m3", Range::positive(), 9.81) * 1e3;
    fluid.water_level = t->real("water_level", Range::any());
    fluid.from_stage = t->integer("from_stage", 0, 100000, 0);
    fluid.porosity_update = t->boolean("porosity_update", true);
    t->finish();
  }

  for (TableReader t : root.tables("motion")) {
    MotionEntry m = read_motion(t);
    config.motions[m.name] = std::move(m);
  }
  std::optional<long long> statistics_stage;
  ErrorContext statistics_context;
  if (auto t = root.optional_table("output")) {
    config.output.vtk_interval = t->real("vtk_interval_s", Range::non_negative(), 0.0);
    config.output.spectrum_periods = t->reals("spectrum_periods_s", Range::positive(), {});
    config.output.timing = t->boolean("timing", false);
    if (t->has("statistics_stage")) {
      statistics_context = t->context("statistics_stage");
      statistics_stage = t->integer("statistics_stage", 0, 100000);
    }
    t->finish();
  }
  if (config.output.spectrum_periods.empty()) {
    for (int i = 0; i <= 40; ++i)
      config.output.spectrum_periods.push_back(0.02 * std::pow(200.0, i / 40.0));
  }

  // Every stage is read before any runs, so a bad key fails before a long run.
  for (TableReader st : root.tables("stage", true)) {
    config.stages.push_back(
        read_stage(st, config.materials_by_name, config.motions, config.fluid.on));
  }
  if (statistics_stage) {
    const auto k = static_cast<std::size_t>(*statistics_stage);
    if (k >= config.stages.size() || !config.stages[k].dynamic) {
      statistics_context.value = std::to_string(*statistics_stage);
      statistics_context.allowed = "the index of a dynamic [[stage]]";
      throw input_error("statistics_stage is not a dynamic stage", statistics_context);
    }
    config.output.statistics_stage = k;
  } else {
    config.output.statistics_stage = config.stages.size();
    for (std::size_t k = 0; k < config.stages.size(); ++k) {
      const StageConfig& sc = config.stages[k];
      if (!sc.dynamic) continue;
      const bool shaken = !sc.velocities.empty() || sc.compliant_base.has_value();
      if (shaken && config.output.statistics_stage == config.stages.size()) {
        config.output.statistics_stage = k;
      }
    }
    if (config.output.statistics_stage == config.stages.size()) {
      // No input motion: the last dynamic stage (or none at all).
      for (std::size_t k = 0; k < config.stages.size(); ++k) {
        if (config.stages[k].dynamic) config.output.statistics_stage = k;
      }
    }
  }
  {
    // Every node recorder by default.
    std::vector<std::string> nodes;
    for (const Recorder& r : config.recorders)
      if (r.kind == RecorderKind::node) nodes.push_back(r.name);
    SummaryConfig& summary = config.summary;
    summary.displacement = summary.pore_pressure = summary.acceleration = nodes;
    if (auto t = root.optional_table("summary")) {
      summary.frequency_hz = t->real("frequency_hz", Range::positive(), 1.0);
      for (auto [key, list] : {std::pair{"displacement", &summary.displacement},
                               std::pair{"pore_pressure", &summary.pore_pressure},
                               std::pair{"acceleration", &summary.acceleration}}) {
        *list = t->strings(key, nodes);
        for (const std::string& name : *list) {
          if (std::find(nodes.begin(), nodes.end(), name) == nodes.end()) {
            ErrorContext context = t->context(key);
            context.value = name;
            context.allowed = "the name of a node [[recorder]]";
            throw input_error(fmt::format("no node recorder '{}'", name), context);
          }
        }
      }
      t->finish();
    }
  }
  if (auto t = root.optional_table("checkpoint")) {
    config.checkpoint.interval = t->real("interval_s", Range::non_negative(), 0.0);
    config.checkpoint.before_stages = t->boolean("before_stages", false);
    t->finish();
  }
  if (auto t = root.optional_table("restart")) {
    // Both keys are legal here: a study resumed with `study` gives each variant its own
    // `checkpoint` on top of the case. A case (or a study's base) with both is rejected by
    // run_continuum_case, which knows which it is.
    if (t->has("study")) config.restart_study = t->path("study");
    if (t->has("checkpoint") || !config.restart_study) {
      RestartConfig restart;
      restart.context = t->context("checkpoint");
      restart.path = t->path("checkpoint");
      config.restart = std::move(restart);
    }
    t->finish();
  }
  root.finish();
  return config;
}

}  // namespace liquefy::continuum
