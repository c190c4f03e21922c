#include "continuum/model.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <istream>
#include <limits>
#include <map>
#include <numbers>
#include <ostream>
#include <type_traits>
#include <utility>
#include <variant>

#include "core/cancel.hpp"
#include "core/error.hpp"

namespace liquefy::continuum {

namespace {
// Below this many zones a parallel region costs more than the step it splits.
constexpr int kParallelMinimum = 256;
}  // namespace

Sym3 material_strain(const InPlane& e) {
  Sym3 m = Sym3::Zero();
  m(0, 0) = -e.xx;
  m(2, 2) = -e.zz;
  m(0, 2) = m(2, 0) = -e.xz;
  return m;
}

InPlane solver_stress(const Sym3& s) {
  return {-s(0, 0), -s(2, 2), -0.5 * (s(0, 2) + s(2, 0))};
}

material::UpdateInfo update_with_retries_in_place(const material::MaterialModel& model,
                                                  material::MaterialState& state,
                                                  const Sym3& increment,
                                                  const material::IntegrationOptions& options,
                                                  RetryCount& count) {
  // In place (material::update_state): the zone pass runs this for every triangle of every
  // step, and copying results and states through return values cost 5 % of a LEAP step.
  material::UpdateInfo info = material::update_state(model, state, increment, options);
  if (info.status != material::Status::failed) return info;
  // The documented retry (docs/continuum.md, "Material update retries"), in order: the same
  // integration with 10 and then 100 times the cutting-plane iterations on the whole increment
  // (the liquefied states the default cannot integrate hit the iteration cap: the return
  // converges slowly where its normal fallback acts), then 10 times the iterations in 4 and in
  // 16 parts, then error-controlled sub-stepping (step doubling, sub-increments sized by the
  // local error) on the whole increment and in 4 and 16 parts; each part integrated from the
  // end of the previous one. Which of them gets through a failing state is erratic (the third
  // failing state of the full LEAP run: 100 × whole and 10 × in 4 parts succeed, 10 × whole and
  // every error-controlled split fail), hence several. The first that succeeds is kept; every
  // attempt is counted.
  struct Attempt {
    bool error_controlled;  // else the caller's rule
    int iteration_factor;
    int parts;
  };
  constexpr std::array<Attempt, 7> kLadder{{{false, 10, 1},
                                            {false, 100, 1},
                                            {false, 10, 4},
                                            {false, 10, 16},
                                            {true, 1, 1},
                                            {true, 1, 4},
                                            {true, 1, 16}}};
  for (const Attempt& attempt : kLadder) {
    ++count.attempts;
    material::IntegrationOptions retry = options;
    if (attempt.error_controlled) retry.substepping = material::SubsteppingRule::error_controlled;
    retry.max_iterations = options.max_iterations * attempt.iteration_factor;
    material::MaterialState part = state;  // the start: a failed update leaves `state` as it was
    material::UpdateInfo last;
    int substeps = 0;
    bool ok = true;
    for (int i = 0; i < attempt.parts && ok; ++i) {
      last = material::update_state(model, part, increment / attempt.parts, retry);
      substeps += last.substeps;
      ok = last.status != material::Status::failed;
    }
    if (ok) {
      last.substeps = substeps;
      state = std::move(part);
      return last;
    }
    info.substeps += substeps;
  }
  ++count.failed;
  return info;
}

material::MaterialUpdate update_with_retries(const material::MaterialModel& model,
                                             const material::MaterialState& start,
                                             const Sym3& increment,
                                             const material::IntegrationOptions& options,
                                             RetryCount& count) {
  material::MaterialUpdate result{start, {}, Mat6::Zero()};
  result.info = update_with_retries_in_place(model, result.state, increment, options, count);
  return result;
}

Model::Model(Grid grid) : grid_(std::move(grid)) {
  grid_.validate();
  const auto nz = grid_.zones.size();
  const auto nn = grid_.nodes.size();
  geometry_.resize(nz);
  zones_.resize(nz);
  for (std::size_t z = 0; z < nz; ++z) {
    std::array<Point2, 4> p;
    for (int k = 0; k < 4; ++k) p[k] = grid_.nodes[grid_.zones[z][k]];
    geometry_[z] = quad_geometry(p);
  }
  node_zones_.resize(nn);
  for (std::size_t z = 0; z < nz; ++z) {
    for (int k = 0; k < 4; ++k) node_zones_[grid_.zones[z][k]].push_back({static_cast<int>(z), k});
  }
  displacement_.assign(nn, {0.0, 0.0});
  velocity_.assign(nn, {0.0, 0.0});
  acceleration_.assign(nn, {0.0, 0.0});
  gravity_force_.assign(nn, {0.0, 0.0});
  traction_force_.assign(nn, {0.0, 0.0});
  mass_.assign(nn, 0.0);
  bc_.resize(nn);
  pore_pressure_.assign(nn, 0.0);
  reference_pore_pressure_.assign(nn, 0.0);
  storage_.assign(nn, 0.0);
  pressure_fixed_.assign(nn, 0);
  node_active_.assign(nn, 0);
  unbalanced_.assign(nn, 0.0);
  reaction_.assign(nn, {0.0, 0.0});
  dashpot_.assign(nn, {0.0, 0.0});
  zone_force_.resize(nz);
  zone_fluid_.resize(nz);
  zone_storage_.assign(nz, 0.0);
  pressure_force_.resize(nz);
}

std::vector<int> Model::zones_of(const std::string& group) const {
  return grid_.zone_group(group);
}
std::vector<int> Model::nodes_of(const std::string& group) const {
  return grid_.node_group(group);
}

void Model::set_material(const std::string& group, const material::MaterialModel& model,
                         double void_ratio, const Sym3& stress) {
  for (int z : zones_of(group)) {
    Zone& zone = zones_[z];
    zone.model = model;
    for (auto& s : zone.state) s = material::initial_state(model, stress, void_ratio);
    zone.has_material = true;
  }
  dirty_ = true;
}

void Model::switch_material(const std::string& group, const material::MaterialModel& model,
                            double void_ratio) {
  for (int z : zones_of(group)) {
    Zone& zone = zones_[z];
    for (auto& s : zone.state) {
      const double e = void_ratio > 0 ? void_ratio : material::void_ratio(s);
      s = material::initial_state(model, material::stress(s), e);
    }
    zone.model = model;
    zone.has_material = true;
  }
  dirty_ = true;
}

void Model::assign_model(const std::string& group, const material::MaterialModel& model) {
  for (int z : zones_of(group)) {
    zones_[z].model = model;
    zones_[z].has_material = true;
  }
  dirty_ = true;
}

void Model::set_zone_stress(int zone, const Sym3& stress, double void_ratio) {
  Zone& z = zones_[zone];
  if (!z.has_material)
    throw input_error(fmt::format("zone {} has no material yet", zone), {.key = "zone"});
  for (auto& s : z.state) s = material::initial_state(z.model, stress, void_ratio);
}

void Model::set_density(const std::string& group, double density) {
  if (!(density > 0)) {
    throw input_error("density must be positive",
                      {.key = "density", .value = fmt::format("{}", density), .allowed = "> 0"});
  }
  for (int z : zones_of(group)) zones_[z].density = density;
  dirty_ = true;
}

void Model::set_permeability(const std::string& group, double k) {
  if (!(k > 0) || !std::isfinite(k)) {
    throw input_error(fmt::format("permeability of zone group '{}' must be positive", group),
                      {.key = "permeability", .value = fmt::format("{}", k), .allowed = "> 0 m/s"});
  }
  for (int z : zones_of(group)) zones_[z].permeability = k;
}

void Model::set_active(const std::string& group, bool active) {
  for (int z : zones_of(group)) zones_[z].active = active;
  dirty_ = true;
}

void Model::fix(const std::string& group, Axis axis) {
  for (int n : nodes_of(group)) {
    DofBc& bc = bc_[n][static_cast<int>(axis)];
    if (bc.history) {
      throw input_error(
          fmt::format(
              "node {} of group '{}' has a prescribed velocity in {} and cannot also be fixed", n,
              group, axis == Axis::x ? "x" : "z"),
          {.key = "boundary.fix", .value = group});
    }
    bc.fixed = true;
  }
}

void Model::free(const std::string& group, Axis axis) {
  for (int n : nodes_of(group)) bc_[n][static_cast<int>(axis)].fixed = false;
}

void Model::prescribe_velocity(const std::string& group, Axis axis,
                               std::shared_ptr<const TimeSeries> history, double scale) {
  for (int n : nodes_of(group)) {
    DofBc& bc = bc_[n][static_cast<int>(axis)];
    if (bc.fixed) {
      throw input_error(
          fmt::format(
              "node {} of group '{}' is fixed in {} and cannot also follow a velocity history", n,
              group, axis == Axis::x ? "x" : "z"),
          {.key = "boundary.velocity", .value = group});
    }
    bc.history = history;
    bc.scale = scale;
  }
}

void Model::clear_prescribed_velocity(const std::string& group, Axis axis) {
  for (int n : nodes_of(group)) bc_[n][static_cast<int>(axis)].history.reset();
}

void Model::set_compliant_base(const std::string& group, double density, double vs, double vp,
                               std::shared_ptr<const TimeSeries> input_velocity) {
  if (!(density > 0) || !(vs > 0) || !(vp > vs)) {
    throw input_error(
        "compliant base needs density > 0 and 0 < V_s < V_p",
        {.key = "compliant_base", .value = fmt::format("rho={} vs={} vp={}", density, vs, vp)});
  }
  std::vector<char> in(grid_.nodes.size(), 0);
  for (int n : nodes_of(group)) {
    in[n] = 1;
    for (int d = 0; d < 2; ++d) {
      if (bc_[n][d].fixed && d == 0) {
        throw input_error(fmt::format("node {} of compliant base '{}' is fixed in x", n, group),
                          {.key = "compliant_base", .value = group});
      }
    }
  }
  std::map<std::pair<int, int>, int> edge_count;
  for (const auto& c : grid_.zones) {
    for (int k = 0; k < 4; ++k) ++edge_count[std::minmax(c[k], c[(k + 1) % 4])];
  }
  dashpot_.assign(grid_.nodes.size(), {0.0, 0.0});
  for (const auto& c : grid_.zones) {
    for (int k = 0; k < 4; ++k) {
      const int a = c[k], b = c[(k + 1) % 4];
      if (!in[a] || !in[b] || edge_count[std::minmax(a, b)] != 1) continue;
      const double half = 0.5 * std::hypot(grid_.nodes[b].x - grid_.nodes[a].x,
                                           grid_.nodes[b].z - grid_.nodes[a].z);
      for (int n : {a, b}) {
        dashpot_[n][0] += density * vs * half;
        dashpot_[n][1] += density * vp * half;
      }
    }
  }
  base_input_ = std::move(input_velocity);
}

void Model::set_normal_pressure(const std::string& group,
                                const std::function<double(Point2)>& pressure) {
  const auto& members = nodes_of(group);
  std::vector<char> in(grid_.nodes.size(), 0);
  for (int n : members) in[n] = 1;
  // An edge on the boundary belongs to exactly one zone; CCW order makes (dz, −dx) outward.
  std::map<std::pair<int, int>, int> edge_count;
  for (const auto& c : grid_.zones) {
    for (int k = 0; k < 4; ++k) ++edge_count[std::minmax(c[k], c[(k + 1) % 4])];
  }
  for (const auto& c : grid_.zones) {
    for (int k = 0; k < 4; ++k) {
      const int a = c[k], b = c[(k + 1) % 4];
      if (!in[a] || !in[b] || edge_count[std::minmax(a, b)] != 1) continue;
      const Point2 pa = grid_.nodes[a], pb = grid_.nodes[b];
      const double dx = pb.x - pa.x, dz = pb.z - pa.z;
      const double qa = pressure(pa), qb = pressure(pb);
      // Linear pressure along the edge: consistent nodal shares L(2q_a + q_b)/6, L(q_a + 2q_b)/6;
      // the outward normal times L is (dz, −dx), and pressure pushes inward.
      const double sa = (2 * qa + qb) / 6.0, sb = (qa + 2 * qb) / 6.0;
      traction_force_[a][0] -= sa * dz;
      traction_force_[a][1] += sa * dx;
      traction_force_[b][0] -= sb * dz;
      traction_force_[b][1] += sb * dx;
    }
  }
}

void Model::clear_normal_pressure() {
  traction_force_.assign(grid_.nodes.size(), {0.0, 0.0});
}

void Model::enable_fluid(const FluidProperties& fluid) {
  if (!(fluid.water_bulk_modulus > 0) || !(fluid.water_unit_weight > 0)) {
    throw input_error("fluid bulk modulus and unit weight must be positive",
                      {.key = "fluid",
                       .value = fmt::format("K_w={} gamma_w={}", fluid.water_bulk_modulus,
                                            fluid.water_unit_weight)});
  }
  fluid_ = fluid;
  fluid_enabled_ = true;
  dirty_ = true;
}

void Model::fix_pore_pressure(const std::string& group,
                              const std::function<double(Point2)>& pressure) {
  for (int n : nodes_of(group)) {
    pressure_fixed_[n] = 1;
    pore_pressure_[n] = pressure(grid_.nodes[n]);
  }
  dirty_ = true;
}

void Model::free_pore_pressure(const std::string& group) {
  for (int n : nodes_of(group)) pressure_fixed_[n] = 0;
}

void Model::initialize_hydrostatic(double water_level) {
  for (std::size_t n = 0; n < grid_.nodes.size(); ++n) {
    pore_pressure_[n] =
        std::max(0.0, fluid_.water_density() * gravity_ * (water_level - grid_.nodes[n].z));
  }
  dirty_ = true;
}

void Model::set_reference_state() {
  reference_pore_pressure_ = pore_pressure_;
  for (std::size_t z = 0; z < zones_.size(); ++z) {
    zones_[z].reference_vertical_stress = effective_stress(static_cast<int>(z))(2, 2);
    zones_[z].strain = {};
  }
}

void Model::reset_displacements() {
  for (auto& d : displacement_) d = {0.0, 0.0};
}

double Model::zone_porosity(int z) const {
  double e = 0.0;
  for (const auto& s : zones_[z].state) e += 0.25 * material::void_ratio(s);
  return e / (1.0 + e);
}

double Model::zone_constrained_modulus(int z) const {
  const Zone& zone = zones_[z];
  double m = 0.0;
  material::IntegrationOptions opt = integration_;
  opt.tangent = material::TangentKind::elastic;
  for (const auto& s : zone.state) {
    const auto r = material::update(zone.model, s, Sym3::Zero(), opt);
    m = std::max({m, r.tangent(0, 0), r.tangent(2, 2)});
  }
  return m;
}

void Model::build_pressure_force_operators() {
  for (std::size_t z = 0; z < zones_.size(); ++z) {
    const QuadGeometry& g = geometry_[z];
    pressure_force_[z] = {};
    for (int t = 0; t < 4; ++t) {
      for (int k = 0; k < 3; ++k) {
        pressure_force_[z][kTriangleCorners[t][k]][0] +=
            0.5 * g.triangle_area[t] * g.gradient[t][k][0];
        pressure_force_[z][kTriangleCorners[t][k]][1] +=
            0.5 * g.triangle_area[t] * g.gradient[t][k][1];
      }
    }
  }
}

void Model::assemble() {
  const auto nn = grid_.nodes.size();
  std::fill(node_active_.begin(), node_active_.end(), 0);
  gravity_force_.assign(nn, {0.0, 0.0});
  storage_.assign(nn, 0.0);
  for (std::size_t z = 0; z < zones_.size(); ++z) {
    const Zone& zone = zones_[z];
    if (!zone.active) continue;
    if (!zone.has_material || !(zone.density > 0)) {
      throw input_error(
          fmt::format("active zone {} has no material or density", z),
          {.key = "zone", .value = std::to_string(z), .allowed = "a material and a density > 0"});
    }
    const double porosity = fluid_enabled_ ? zone_porosity(static_cast<int>(z)) : 0.0;
    for (int k = 0; k < 4; ++k) {
      const int n = grid_.zones[z][k];
      node_active_[n] = 1;
      gravity_force_[n][1] -= zone.density * geometry_[z].corner_area[k] * gravity_;
      if (fluid_enabled_)
        storage_[n] += 0.25 * porosity / fluid_.water_bulk_modulus * geometry_[z].area;
    }
  }
  build_pressure_force_operators();
  dirty_ = false;
}

TimestepInfo Model::timestep_info(const DynamicOptions& options) {
  if (dirty_) assemble();
  TimestepInfo info;
  info.mechanical = std::numeric_limits<double>::infinity();
  info.skeleton = std::numeric_limits<double>::infinity();
  info.fluid = std::numeric_limits<double>::infinity();
  for (std::size_t z = 0; z < zones_.size(); ++z) {
    if (!zones_[z].active) continue;
    const double skeleton = zone_constrained_modulus(static_cast<int>(z));
    const double fluid =
        fluid_enabled_ ? fluid_.water_bulk_modulus / zone_porosity(static_cast<int>(z)) : 0.0;
    const double size = geometry_[z].area / geometry_[z].max_diagonal;
    info.mechanical =
        std::min(info.mechanical, size / std::sqrt((skeleton + fluid) / zones_[z].density));
    info.skeleton = std::min(info.skeleton, size / std::sqrt(skeleton / zones_[z].density));
  }
  if (fluid_enabled_ && flow_) {
    // Gershgorin bound on the conductance matrix: forward Euler stays stable while
    // Δt ≤ 2 S_n / Σ_m |H_nm| at every free node.
    std::vector<double> row(grid_.nodes.size(), 0.0);
    for (std::size_t z = 0; z < zones_.size(); ++z) {
      if (!zones_[z].active) continue;
      const double mobility = zones_[z].permeability / fluid_.water_unit_weight;
      const QuadGeometry& g = geometry_[z];
      for (int t = 0; t < 4; ++t) {
        double sum = 0.0;
        for (int k = 0; k < 3; ++k) sum += std::hypot(g.gradient[t][k][0], g.gradient[t][k][1]);
        for (int k = 0; k < 3; ++k) {
          row[grid_.zones[z][kTriangleCorners[t][k]]] +=
              0.5 * g.triangle_area[t] * mobility *
              std::hypot(g.gradient[t][k][0], g.gradient[t][k][1]) * sum;
        }
      }
    }
    for (std::size_t n = 0; n < row.size(); ++n) {
      if (row[n] > 0 && !pressure_fixed_[n])
        info.fluid = std::min(info.fluid, 2.0 * storage_[n] / row[n]);
    }
  }
  // Stiffness-proportional damping lowers the limit: Δt ≤ (2/ω_max)(√(1+λ²) − λ), λ = βω_max/2.
  // It damps the effective stress only, so it acts on the skeleton's highest frequency; the
  // undamped pore-fluid stiffness keeps its own (undamped) limit.
  const double omega = 2.0 * std::numbers::pi * options.rayleigh_frequency;
  const double beta = options.rayleigh_xi / omega;
  const double omega_max = 2.0 / info.skeleton;
  const double lambda = 0.5 * beta * omega_max;
  info.rayleigh_factor = std::sqrt(1.0 + lambda * lambda) - lambda;
  info.chosen = options.safety_factor *
                std::min({info.mechanical, info.skeleton * info.rayleigh_factor, info.fluid});
  return info;
}

void Model::prepare_dynamic(const DynamicOptions& options) {
  const TimestepInfo info = timestep_info(options);
  if (options.timestep > 0) {
    const double limit = info.chosen / options.safety_factor;
    if (options.timestep > limit) {
      throw input_error(fmt::format("time step {:.4g} s is above the stable limit {:.4g} s",
                                    options.timestep, limit),
                        {.key = "dynamic.timestep",
                         .value = fmt::format("{}", options.timestep),
                         .allowed = fmt::format("<= {:.4g}", limit)});
    }
    dt_ = options.timestep;
  } else {
    dt_ = info.chosen;
  }
  const double omega = 2.0 * std::numbers::pi * options.rayleigh_frequency;
  rayleigh_alpha_ = options.rayleigh_xi * omega;
  rayleigh_beta_ = options.rayleigh_xi / omega;
  dynamic_local_damping_ = options.local_damping;
  mass_.assign(grid_.nodes.size(), 0.0);
  for (std::size_t z = 0; z < zones_.size(); ++z) {
    if (!zones_[z].active) continue;
    for (int k = 0; k < 4; ++k)
      mass_[grid_.zones[z][k]] += zones_[z].density * geometry_[z].corner_area[k];
  }
  dynamic_masses_ = true;
}

[[noreturn]] void Model::material_failure(const Failure& failure) const {
  const int z = failure.zone, t = failure.triangle;
  const Sym3 s = material::stress(zones_[z].state[t]);
  const Sym3& d = failure.increment;
  throw Error(
      ErrorKind::numerical,
      fmt::format("material update failed in zone {} (triangle {}, model {}) during {} at t = "
                  "{:.6g} s, step {}, and in every retry: "
                  "stress xx={:.6g} yy={:.6g} zz={:.6g} xz={:.6g} Pa, e={:.4f}, substeps {}; "
                  "strain increment (compression positive) xx={:.17g} yy={:.17g} zz={:.17g} "
                  "xz={:.17g}; start state: {}",
                  z, t, material::model_name(zones_[z].model), stage_name_, time_, steps_, s(0, 0),
                  s(1, 1), s(2, 2), s(0, 2), material::void_ratio(zones_[z].state[t]),
                  failure.substeps, d(0, 0), d(1, 1), d(2, 2), d(0, 2),
                  material::describe(zones_[z].state[t])),
      {.key = fmt::format("zone.{}", z)});
}

std::uint64_t Model::material_updates() const {
  std::uint64_t count = 0;
  for (const Zone& zone : zones_) count += zone.updates;
  return count;
}

std::uint64_t Model::material_substeps() const {
  std::uint64_t count = 0;
  for (const Zone& zone : zones_) count += zone.substeps;
  return count;
}

std::uint64_t Model::material_retries() const {
  std::uint64_t count = 0;
  for (const Zone& zone : zones_) count += zone.retries;
  return count;
}

namespace {
// The continuum owns the averaging, so it shifts the stress of a state it holds; every
// state of the library keeps its effective stress in `stress` (compression positive).
void shift_mean_stress(material::MaterialState& state, double shift) {
  std::visit([shift](auto& s) { s.stress += shift * Sym3::Identity(); }, state);
}
}  // namespace

void Model::average_overlay_pressure(int z) {
  Zone& zone = zones_[z];
  const QuadGeometry& g = geometry_[z];
  for (int overlay = 0; overlay < 2; ++overlay) {
    const int t1 = 2 * overlay, t2 = t1 + 1;
    const double p1 = tensor::mean(material::stress(zone.state[t1]));
    const double p2 = tensor::mean(material::stress(zone.state[t2]));
    // Equal pressures (elastic zones, homogeneous strain) stay bitwise untouched: the
    // weighted mean of two equal numbers need not round back to them.
    if (p1 == p2) continue;
    const double a1 = g.triangle_area[t1], a2 = g.triangle_area[t2];
    const double mean = (a1 * p1 + a2 * p2) / (a1 + a2);
    for (const auto& [t, p] : {std::pair{t1, p1}, std::pair{t2, p2}}) {
      material::MaterialState averaged = zone.state[t];
      shift_mean_stress(averaged, mean - p);
      const material::DriftOutcome outcome =
          material::drift_correct_if_outside(zone.model, averaged, integration_);
      if (outcome != material::DriftOutcome::inside) ++zone.drift_corrections;
      if (outcome == material::DriftOutcome::failed) {
        // The triangle's own integrated state is on or inside the surface: keep it rather
        // than a state outside, and count it (Model::drift_fallbacks).
        ++zone.drift_fallbacks;
      } else {
        zone.state[t] = std::move(averaged);
      }
    }
  }
}

namespace {
// States of the library are plain aggregates of doubles (Sym3 is a fixed-size Eigen matrix of
// doubles; no flags, no heap: the checkpoint stores them as bytes too), so the zone average
// of A.3.4 is the weighted mean of their doubles, field by field.
template <class State>
constexpr bool kAllDoubles = sizeof(State) % sizeof(double) == 0 && alignof(State) <= 16;
static_assert(sizeof(material::LinearElasticState) == sizeof(Sym3) + sizeof(double));
static_assert(sizeof(material::MohrCoulombState) == sizeof(Sym3) + 2 * sizeof(double));
static_assert(sizeof(Sym3) == 9 * sizeof(double));

template <class State>
State weighted_mean(const std::array<material::MaterialState, 4>& states,
                    const std::array<double, 4>& weights) {
  static_assert(kAllDoubles<State> && std::is_standard_layout_v<State>);
  constexpr std::size_t count = sizeof(State) / sizeof(double);
  // The doubles are read where they lie (a memcpy of one double is a load): copying each
  // state out whole first cost a third of the averaging.
  std::array<const char*, 4> bytes;
  for (int t = 0; t < 4; ++t) bytes[t] = reinterpret_cast<const char*>(&std::get<State>(states[t]));
  State mean = std::get<State>(states[0]);
  char* out = reinterpret_cast<char*>(&mean);
  for (std::size_t i = 0; i < count; ++i) {
    double sum = 0.0;
    for (int t = 0; t < 4; ++t) {
      double value;
      std::memcpy(&value, bytes[t] + i * sizeof(double), sizeof(double));
      sum += weights[t] * value;
    }
    std::memcpy(out + i * sizeof(double), &sum, sizeof(double));
  }
  return mean;
}

bool same_bits(const material::MaterialState& a, const material::MaterialState& b) {
  return std::visit(
      [&](const auto& x) {
        using State = std::decay_t<decltype(x)>;
        return std::memcmp(&x, &std::get<State>(b), sizeof(State)) == 0;
      },
      a);
}

// The weights of the zone stress: each overlay ½, its two triangles by area.
std::array<double, 4> zone_weights(const QuadGeometry& g) {
  std::array<double, 4> weights;
  for (int overlay = 0; overlay < 2; ++overlay) {
    const double a1 = g.triangle_area[2 * overlay], a2 = g.triangle_area[2 * overlay + 1];
    weights[2 * overlay] = 0.5 * a1 / (a1 + a2);
    weights[2 * overlay + 1] = 0.5 * a2 / (a1 + a2);
  }
  return weights;
}

material::MaterialState zone_mean(const std::array<material::MaterialState, 4>& states,
                                  const QuadGeometry& g) {
  const std::array<double, 4> weights = zone_weights(g);
  return std::visit(
      [&](const auto& first) -> material::MaterialState {
        using State = std::decay_t<decltype(first)>;
        return weighted_mean<State>(states, weights);
      },
      states[0]);
}

bool all_same_bits(const std::array<material::MaterialState, 4>& states) {
  return same_bits(states[0], states[1]) && same_bits(states[0], states[2]) &&
         same_bits(states[0], states[3]);
}
}  // namespace

void Model::average_zone_state(int z) {
  Zone& zone = zones_[z];
  // A homogeneously strained zone (all four updates alike) is left bitwise untouched: a
  // weighted mean of equal numbers need not round back to them.
  if (all_same_bits(zone.state)) return;
  material::MaterialState mean = zone_mean(zone.state, geometry_[z]);
  const material::DriftOutcome outcome =
      material::drift_correct_if_outside(zone.model, mean, integration_);
  if (outcome != material::DriftOutcome::inside) ++zone.drift_corrections;
  if (outcome == material::DriftOutcome::failed) {
    // Each triangle's own integrated state is on or inside the surface: keep them rather
    // than a state outside, and count it (Model::drift_fallbacks).
    ++zone.drift_fallbacks;
    return;
  }
  for (auto& state : zone.state) state = mean;
}

void Model::average_zone_variables(int z) {
  Zone& zone = zones_[z];
  if (all_same_bits(zone.state)) return;
  const material::MaterialState mean = zone_mean(zone.state, geometry_[z]);
  for (auto& state : zone.state) {
    // The zone's variables under the triangle's own stress.
    material::MaterialState shared = mean;
    std::visit([&](auto& s) { s.stress = material::stress(state); }, shared);
    const material::DriftOutcome outcome =
        material::drift_correct_if_outside(zone.model, shared, integration_);
    if (outcome != material::DriftOutcome::inside) ++zone.drift_corrections;
    if (outcome == material::DriftOutcome::failed) {
      // The triangle's own integrated state is on or inside its surface: keep it rather than
      // a state outside, and count it (Model::drift_fallbacks).
      ++zone.drift_fallbacks;
      continue;
    }
    state = std::move(shared);
  }
}

void Model::zone_pass(double dt, bool dynamic, bool update_fluid) {
  const int nz = zone_count();
  const double mobility_scale = fluid_enabled_ ? 1.0 / fluid_.water_unit_weight : 0.0;
  const bool rayleigh = dynamic && rayleigh_beta_ > 0;
  const double water_weight = fluid_.water_density() * gravity_;  // ρ_w g of the model's gravity
  // Zones cost unevenly (plastic ones sub-step): dynamic chunks balance the threads. Each
  // zone is computed by one thread whatever the schedule, so results stay bitwise.
#pragma omp for schedule(dynamic, 16)
  for (int z = 0; z < nz; ++z) {
    Zone& zone = zones_[z];
    auto& force = zone_force_[z];
    auto& fluid = zone_fluid_[z];
    if (!zone.active) {
      force = {};
      fluid = {};
      zone_storage_[z] = 0.0;
      continue;
    }
    const auto& c = grid_.zones[z];
    const QuadGeometry& g = geometry_[z];
    std::array<std::array<double, 2>, 4> v;
    for (int k = 0; k < 4; ++k) v[k] = velocity_[c[k]];
    std::array<InPlane, 4> strain;
    std::array<double, 4> volumetric;
    mixed_strain_increments(g, v, dt, strain, volumetric);

    std::array<InPlane, 4> stress, before;
    bool failed = false;
    for (int t = 0; t < 4 && !failed; ++t) {
      before[t] = solver_stress(material::stress(zone.state[t]));
      const bool moving = strain[t].xx != 0.0 || strain[t].zz != 0.0 || strain[t].xz != 0.0;
      if (moving) {
        const Sym3 increment = material_strain(strain[t]);
        RetryCount retries;
        const material::UpdateInfo info = update_with_retries_in_place(
            zone.model, zone.state[t], increment, integration_, retries);
        zone.retries += retries.attempts;
        zone.retries_failed += retries.failed;
        if (info.status == material::Status::failed) {
          // An exception must not leave a parallel region: note the lowest failing zone (the
          // same for any thread count) and throw after the region.
#pragma omp critical(continuum_material_failure)
          if (failure_.zone < 0 || z < failure_.zone) failure_ = {z, t, info.substeps, increment};
          failed = true;
          break;
        }
        ++zone.updates;
        zone.substeps += static_cast<std::uint64_t>(info.substeps);
      }
    }
    if (failed) {
      force = {};
      fluid = {};
      continue;
    }
    if (zone_state_ == ZoneStateMode::zone) {
      average_zone_state(z);
    } else {
      if (average_pressure_) average_overlay_pressure(z);
      if (zone_state_ == ZoneStateMode::variables) average_zone_variables(z);
    }
    for (int t = 0; t < 4; ++t) {
      stress[t] = solver_stress(material::stress(zone.state[t]));
      zone.stress_increment[t] = {stress[t].xx - before[t].xx, stress[t].zz - before[t].zz,
                                  stress[t].xz - before[t].xz};
    }
    for (int overlay = 0; overlay < 2; ++overlay) {
      const double a1 = g.triangle_area[2 * overlay], a2 = g.triangle_area[2 * overlay + 1],
                   w = 0.5 / (a1 + a2);
      const InPlane& e1 = strain[2 * overlay];
      const InPlane& e2 = strain[2 * overlay + 1];
      zone.strain.xx += w * (a1 * e1.xx + a2 * e2.xx);
      zone.strain.zz += w * (a1 * e1.zz + a2 * e2.zz);
      zone.strain.xz += w * (a1 * e1.xz + a2 * e2.xz);
    }

    std::array<InPlane, 4> total;
    for (int t = 0; t < 4; ++t) {
      total[t] = stress[t];
      if (rayleigh) {
        // Stiffness-proportional Rayleigh part: β times the effective stress rate.
        const double f = rayleigh_beta_ / dt;
        total[t].xx += f * zone.stress_increment[t].xx;
        total[t].zz += f * zone.stress_increment[t].zz;
        total[t].xz += f * zone.stress_increment[t].xz;
      }
    }
    mixed_nodal_forces(g, total, force);

    fluid = {0.0, 0.0, 0.0, 0.0};
    if (update_fluid) {
      const double mobility = zone.permeability * mobility_scale;
      for (int t = 0; t < 4; ++t) {
        const auto& tc = kTriangleCorners[t];
        const double w = 0.5 * g.triangle_area[t];
        double gx = 0.0, gz = 0.0;
        if (flow_) {
          for (int k = 0; k < 3; ++k) {
            gx += pore_pressure_[c[tc[k]]] * g.gradient[t][k][0];
            gz += pore_pressure_[c[tc[k]]] * g.gradient[t][k][1];
          }
        }
        // Darcy q = −(k/γ_w)(∇u + ρ_w g e_z) with z up; inflow to node n is ∫ ∇N_n · q.
        const double qx = -mobility * gx;
        const double qz = flow_ ? -mobility * (gz + water_weight) : 0.0;
        for (int k = 0; k < 3; ++k) {
          const double inflow = w * (g.gradient[t][k][0] * qx + g.gradient[t][k][1] * qz) * dt;
          fluid[tc[k]] += inflow;
        }
      }
      // The volume change goes to the corners in quarters, the transpose of the zone-mean
      // pore pressure that loads them: the coupling stays symmetric (and stable).
      double volume_change = 0.0;
      for (int t = 0; t < 4; ++t) volume_change += 0.5 * g.triangle_area[t] * volumetric[t];
      for (int k = 0; k < 4; ++k) fluid[k] -= 0.25 * volume_change;
      if (porosity_update_) {
        // Storage from the porosity the material's void ratio reached this step (spec: n
        // from the zone void ratio), same expression as assemble().
        double e = 0.0;
        for (const auto& state : zone.state) e += 0.25 * material::void_ratio(state);
        zone_storage_[z] = 0.25 * (e / (1.0 + e)) / fluid_.water_bulk_modulus * g.area;
      }
    }
  }
}

void Model::fluid_pass() {
  const int nn = node_count();
#pragma omp for schedule(static)
  for (int n = 0; n < nn; ++n) {
    if (!node_active_[n] || pressure_fixed_[n]) continue;
    double storage = storage_[n];
    if (porosity_update_) {
      storage = 0.0;
      for (const auto& [z, k] : node_zones_[n]) storage += zone_storage_[z];
    }
    if (!(storage > 0)) continue;
    double change = 0.0;
    for (const auto& [z, k] : node_zones_[n]) change += zone_fluid_[z][k];
    pore_pressure_[n] += change / storage;
  }
}

void Model::node_pass(double dt, bool dynamic, double local_damping) {
  const int nn = node_count();
  const double t_half = time_ + 0.5 * dt;
  // Last pass of a step: the end of the enclosing parallel region is the barrier.
#pragma omp for schedule(static) nowait
  for (int n = 0; n < nn; ++n) {
    if (!node_active_[n]) continue;
    std::array<double, 2> f = {gravity_force_[n][0] + traction_force_[n][0],
                               gravity_force_[n][1] + traction_force_[n][1]};
    for (const auto& [z, k] : node_zones_[n]) {
      f[0] += zone_force_[z][k][0];
      f[1] += zone_force_[z][k][1];
    }
    if (fluid_enabled_) {
      // Total stress σ' − u I with the zone-mean u: its part of −½ Σ A_t σ ∇N is u·(½ Σ A_t ∇N).
      // The zone means are formed here (four times per zone) rather than in a zone loop of
      // their own: that loop would cost a barrier per step.
      for (const auto& [z, k] : node_zones_[n]) {
        const double u = zone_pore_pressure(z);
        f[0] += u * pressure_force_[z][k][0];
        f[1] += u * pressure_force_[z][k][1];
      }
    }
    for (int d = 0; d < 2; ++d) {
      const DofBc& bc = bc_[n][d];
      const double v_old = velocity_[n][d];
      double v_new;
      reaction_[n][d] = 0.0;
      if (bc.fixed) {
        v_new = 0.0;
        reaction_[n][d] = -f[d];
        f[d] = 0.0;
      } else if (bc.history) {
        v_new = bc.scale * bc.history->at(t_half);
        reaction_[n][d] = -f[d];
        f[d] = 0.0;
      } else {
        double fd = f[d];
        if (dynamic && dashpot_[n][d] > 0) {
          // Explicit dashpot on the half-step velocity; the input enters in x only.
          const double input = d == 0 && base_input_ ? 2.0 * base_input_->at(time_) : 0.0;
          fd += dashpot_[n][d] * (input - v_old);
        }
        if (local_damping > 0 && v_old != 0.0)
          fd -= local_damping * std::abs(fd) * (v_old > 0 ? 1.0 : -1.0);
        if (dynamic && rayleigh_alpha_ > 0) {
          const double h = 0.5 * rayleigh_alpha_ * dt;
          v_new = (v_old * (1.0 - h) + dt * fd / mass_[n]) / (1.0 + h);
        } else {
          v_new = v_old + dt * fd / mass_[n];
        }
      }
      acceleration_[n][d] = (v_new - v_old) / dt;
      velocity_[n][d] = v_new;
      displacement_[n][d] += dt * v_new;
    }
    unbalanced_[n] = std::hypot(f[0], f[1]);
  }
}

StaticResult Model::solve_static(const StaticOptions& options) {
  if (dirty_) assemble();
  // Density scaling: with Δt = 1 each zone gets the mass that puts it at the stability limit
  // divided by the safety factor: ρ' = M (d_max / A)² / s².
  mass_.assign(grid_.nodes.size(), 0.0);
  for (std::size_t z = 0; z < zones_.size(); ++z) {
    if (!zones_[z].active) continue;
    const double scaled =
        zone_constrained_modulus(static_cast<int>(z)) *
        std::pow(geometry_[z].max_diagonal / (geometry_[z].area * options.safety_factor), 2);
    for (int k = 0; k < 4; ++k) mass_[grid_.zones[z][k]] += scaled * geometry_[z].corner_area[k];
  }
  dynamic_masses_ = false;
  for (std::size_t n = 0; n < velocity_.size(); ++n) velocity_[n] = {0.0, 0.0};
  double reference_force = 0.0;
  int active = 0;
  for (std::size_t n = 0; n < grid_.nodes.size(); ++n) {
    if (!node_active_[n]) continue;
    reference_force += std::hypot(gravity_force_[n][0] + traction_force_[n][0],
                                  gravity_force_[n][1] + traction_force_[n][1]);
    ++active;
  }
  reference_force = active > 0 ? reference_force / active : 0.0;
  StaticResult result;
  const bool parallel = zone_count() >= kParallelMinimum;
  for (long step = 0; step < options.max_steps; ++step) {
    if (cancel::requested()) {
      result.interrupted = true;
      break;
    }
    failure_ = {};
#pragma omp parallel if (parallel)
    {
      zone_pass(1.0, false, false);
      if (failure_.zone < 0) node_pass(1.0, false, options.local_damping);
    }
    if (failure_.zone >= 0) material_failure(failure_);
    ++result.steps;
    if (step % 10 == 9 || step + 1 == options.max_steps) {
      double worst = 0.0, internal = 0.0;
      for (int n = 0; n < node_count(); ++n) {
        if (!node_active_[n]) continue;
        worst = std::max(worst, unbalanced_[n]);
        for (const auto& [z, k] : node_zones_[n])
          internal += std::hypot(zone_force_[z][k][0], zone_force_[z][k][1]);
      }
      // Average applied force: the external loads, or the zone forces when there are none
      // (a problem loaded only by prescribed velocities).
      const double denominator =
          reference_force > 0 ? reference_force : internal / std::max(active, 1);
      ratio_ = denominator > 0 ? worst / denominator : 0.0;
      if (ratio_ < options.ratio_limit && step > 10) {
        result.converged = true;
        break;
      }
    }
  }
  for (std::size_t n = 0; n < velocity_.size(); ++n) velocity_[n] = {0.0, 0.0};
  result.ratio = ratio_;
  return result;
}

void Model::dynamic_step() {
  if (dirty_) assemble();
  const bool fluid = fluid_enabled_;
  failure_ = {};
  // One parallel region per step, the passes as worksharing loops inside it: a region costs
  // a fork and a join (µs), which at a few hundred zones is not small against the step.
  // The passes' implicit barriers order them; every thread reads failure_ after the zone
  // loop's barrier, so all take the same branch.
#pragma omp parallel if (zone_count() >= kParallelMinimum)
  {
    zone_pass(dt_, true, fluid);
    if (failure_.zone < 0) {
      if (fluid) fluid_pass();
      node_pass(dt_, true, dynamic_local_damping_);
    }
  }
  if (failure_.zone >= 0) material_failure(failure_);
  time_ += dt_;
  ++steps_;
}

bool Model::run_dynamic(double duration, const DynamicOptions& options,
                        const std::function<void()>& on_step) {
  prepare_dynamic(options);
  const long count = static_cast<long>(std::ceil(duration / dt_ - 1e-9));
  for (long i = 0; i < count; ++i) {
    if (cancel::requested()) return false;
    dynamic_step();
    if (on_step) on_step();
  }
  return true;
}

double Model::excess_pore_pressure(int node) const {
  return pore_pressure_[node] - reference_pore_pressure_[node];
}

double Model::pore_pressure_ratio(int node) const {
  double sigma_v0 = 0.0;
  int count = 0;
  for (const auto& [z, k] : node_zones_[node]) {
    if (!zones_[z].active) continue;
    sigma_v0 += zones_[z].reference_vertical_stress;
    ++count;
  }
  sigma_v0 = count > 0 ? sigma_v0 / count : 0.0;
  return sigma_v0 > 0 ? excess_pore_pressure(node) / sigma_v0 : 0.0;
}

Sym3 Model::effective_stress(int z) const {
  const Zone& zone = zones_[z];
  const QuadGeometry& g = geometry_[z];
  Sym3 s = Sym3::Zero();
  for (int overlay = 0; overlay < 2; ++overlay) {
    const double a1 = g.triangle_area[2 * overlay], a2 = g.triangle_area[2 * overlay + 1];
    s += 0.5 *
         (a1 * material::stress(zone.state[2 * overlay]) +
          a2 * material::stress(zone.state[2 * overlay + 1])) /
         (a1 + a2);
  }
  return s;
}

double Model::zone_pore_pressure(int z) const {
  double u = 0.0;
  for (int n : grid_.zones[z]) u += 0.25 * pore_pressure_[n];
  return u;
}

// The strains are held tension positive (solver convention); users read them compression
// positive, as the stresses.
double Model::shear_strain(int z) const {
  return -2.0 * zones_[z].strain.xz;
}
double Model::volumetric_strain(int z) const {
  return -(zones_[z].strain.xx + zones_[z].strain.zz);
}
std::uint64_t Model::drift_corrections() const {
  std::uint64_t count = 0;
  for (const Zone& zone : zones_) count += zone.drift_corrections;
  return count;
}

std::uint64_t Model::drift_fallbacks() const {
  std::uint64_t count = 0;
  for (const Zone& zone : zones_) count += zone.drift_fallbacks;
  return count;
}

double Model::zone_void_ratio(int z) const {
  double e = 0.0;
  for (const auto& s : zones_[z].state) e += 0.25 * material::void_ratio(s);
  return e;
}

namespace {
template <class T>
void put(std::ostream& out, const T& value) {
  static_assert(std::is_trivially_copyable_v<T>);
  out.write(reinterpret_cast<const char*>(&value), sizeof(T));
}
template <class T>
void get(std::istream& in, T& value) {
  in.read(reinterpret_cast<char*>(&value), sizeof(T));
}
template <class T>
void put_vector(std::ostream& out, const std::vector<T>& v) {
  put(out, v.size());
  out.write(reinterpret_cast<const char*>(v.data()),
            static_cast<std::streamsize>(v.size() * sizeof(T)));
}
template <class T>
void get_vector(std::istream& in, std::vector<T>& v, const char* what) {
  std::size_t size = 0;
  get(in, size);
  if (size != v.size())
    throw Error(ErrorKind::io, fmt::format("checkpoint does not match the model ({})", what));
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(size * sizeof(T)));
}
// Material states are aggregates of doubles and fixed-size Eigen matrices (plain arrays, no
// pointers), so their bytes are their value; Eigen's matrices are just not formally
// trivially copyable. The variant index is stored so a restart into another model fails.
void put_state(std::ostream& out, const material::MaterialState& state) {
  put(out, state.index());
  std::visit(
      [&](const auto& s) {
        static_assert(std::is_standard_layout_v<std::decay_t<decltype(s)>>);
        out.write(reinterpret_cast<const char*>(&s), sizeof(s));
      },
      state);
}
template <std::size_t... I>
void emplace_alternative(material::MaterialState& state, std::size_t index,
                         std::index_sequence<I...>) {
  ((index == I ? (void)state.emplace<I>() : void()), ...);
}
// The state takes the checkpoint's alternative (a restart rebuilds zone models from the case
// without states); Model::load_state then checks it against the zone's model.
void get_state(std::istream& in, material::MaterialState& state) {
  std::size_t index = 0;
  get(in, index);
  if (!in || index >= std::variant_size_v<material::MaterialState>) {
    throw Error(ErrorKind::io, "checkpoint is corrupt (unknown material state)");
  }
  emplace_alternative(state, index,
                      std::make_index_sequence<std::variant_size_v<material::MaterialState>>{});
  std::visit([&](auto& s) { in.read(reinterpret_cast<char*>(&s), sizeof(s)); }, state);
}
constexpr std::uint64_t kCheckpointMagic = 0x4c51465943503033ULL;  // "LQFYCP03"
}  // namespace

void Model::save_state(std::ostream& out) const {
  put(out, kCheckpointMagic);
  put(out, time_);
  put(out, steps_);
  put(out, dt_);
  put_vector(out, displacement_);
  put_vector(out, velocity_);
  put_vector(out, acceleration_);
  put_vector(out, pore_pressure_);
  put_vector(out, reference_pore_pressure_);
  // What assemble(), prepare_dynamic() and solve_static() derived from the state when they
  // ran (porosity-based storage, density-scaled or real masses, ...): recomputing them from
  // the state at the checkpoint would not reproduce an uninterrupted run.
  put(out, dirty_);
  put(out, dynamic_masses_);
  put(out, rayleigh_alpha_);
  put(out, rayleigh_beta_);
  put(out, dynamic_local_damping_);
  put(out, ratio_);
  put_vector(out, mass_);
  put_vector(out, storage_);
  put_vector(out, node_active_);
  put_vector(out, gravity_force_);
  put_vector(out, reaction_);
  put_vector(out, unbalanced_);
  put(out, zones_.size());
  for (const Zone& zone : zones_) {
    for (const auto& state : zone.state) put_state(out, state);
    put(out, zone.stress_increment);
    put(out, zone.strain);
    put(out, zone.reference_vertical_stress);
    put(out, zone.drift_corrections);
    put(out, zone.drift_fallbacks);
    put(out, zone.retries);
    put(out, zone.retries_failed);
  }
}

void Model::load_state(std::istream& in) {
  std::uint64_t magic = 0;
  get(in, magic);
  if (magic != kCheckpointMagic) throw Error(ErrorKind::io, "not a Liquefy continuum checkpoint");
  get(in, time_);
  get(in, steps_);
  get(in, dt_);
  get_vector(in, displacement_, "nodes");
  get_vector(in, velocity_, "nodes");
  get_vector(in, acceleration_, "nodes");
  get_vector(in, pore_pressure_, "nodes");
  get_vector(in, reference_pore_pressure_, "nodes");
  get(in, dirty_);
  get(in, dynamic_masses_);
  get(in, rayleigh_alpha_);
  get(in, rayleigh_beta_);
  get(in, dynamic_local_damping_);
  get(in, ratio_);
  get_vector(in, mass_, "nodes");
  get_vector(in, storage_, "nodes");
  get_vector(in, node_active_, "nodes");
  get_vector(in, gravity_force_, "nodes");
  get_vector(in, reaction_, "nodes");
  get_vector(in, unbalanced_, "nodes");
  std::size_t count = 0;
  get(in, count);
  if (count != zones_.size())
    throw Error(ErrorKind::io, "checkpoint does not match the model (zones)");
  for (std::size_t z = 0; z < zones_.size(); ++z) {
    Zone& zone = zones_[z];
    for (auto& state : zone.state) {
      get_state(in, state);
      if (state.index() != zone.model.index()) {
        throw Error(
            ErrorKind::io,
            fmt::format("checkpoint zone {} holds a state of another model than the case's '{}'", z,
                        material::model_name(zone.model)));
      }
    }
    get(in, zone.stress_increment);
    get(in, zone.strain);
    get(in, zone.reference_vertical_stress);
    get(in, zone.drift_corrections);
    get(in, zone.drift_fallbacks);
    get(in, zone.retries);
    get(in, zone.retries_failed);
  }
  if (!in) throw Error(ErrorKind::io, "checkpoint is truncated");
  // Not in the file: they follow from the geometry, by the same function as in assemble().
  build_pressure_force_operators();
}

}  // namespace liquefy::continuum
