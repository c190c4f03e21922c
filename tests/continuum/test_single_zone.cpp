// Single zone vs the element test (spec verification 5): one zone driven by a homogeneous
// velocity field on its four nodes must reproduce a strain-driven integration of the same
// material through the facade, step for step. This checks the sign conversion, the four
// triangle calls, the overlay averaging and the zone stress.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "continuum/model.hpp"
#include "material/sanisand_table.hpp"

using namespace liquefy;
using namespace liquefy::continuum;

namespace {

// The spec asks < 1 % to the first reversal; a homogeneous zone reproduces the element to
// round-off over the whole path, so anything above round-off is a discretization bug.
constexpr double kIdentical = 1e-9;

struct Comparison {
  double max_error = 0.0;  ///< max |σ_zone − σ_element| over the path, Pa
  double max_stress = 0.0;
  int reversals_seen = 0;
};

/// Drives a 1 m square zone with nodal velocities v = L(t) x, where L comes from `gradient`
/// (dv_x/dx, dv_x/dz, dv_z/dx, dv_z/dz) scaled by a history sign; compares the zone stress
/// with the facade integration of the same increments until `steps` steps.
Comparison compare(const material::MaterialModel& model, const Sym3& stress0, double e0,
                   std::array<double, 4> gradient, const std::function<double(double)>& sign,
                   int steps, double strain_per_step, int compare_until_step) {
  LayeredMeshSpec spec{.x_min = 0, .x_max = 1, .zones_wide = 1, .z_base = 0};
  spec.layers.push_back({"soil", Polyline{{{0.0, 1.0}}}, 1});
  Grid grid = layered_mesh(spec);
  for (int n = 0; n < 4; ++n) grid.node_groups["node" + std::to_string(n)] = {n};
  Model zone(std::move(grid));
  zone.set_material("all", model, e0, stress0);
  zone.set_density("all", 2000);
  zone.set_gravity(0);
  zone.prepare_dynamic({});
  const double rate = strain_per_step / zone.timestep();
  auto history = std::make_shared<TimeSeries>();
  const double period = steps * zone.timestep();
  for (int i = 0; i <= 4000; ++i) {
    const double t = period * i / 4000.0;
    history->time.push_back(t);
    history->value.push_back(rate * sign(t / period));
  }
  for (int n = 0; n < zone.node_count(); ++n) {
    const Point2 p = zone.grid().nodes[n];
    const std::string group = "node" + std::to_string(n);
    zone.prescribe_velocity(group, Axis::x, history, gradient[0] * p.x + gradient[1] * p.z);
    zone.prescribe_velocity(group, Axis::z, history, gradient[2] * p.x + gradient[3] * p.z);
  }
  material::MaterialState element = material::initial_state(model, stress0, e0);
  Comparison out;
  for (int step = 0; step < steps; ++step) {
    // The element sees exactly the increment the zone will see: this step's strains come
    // from the velocities at its start (central differences).
    std::array<std::array<double, 2>, 4> start;
    for (int n = 0; n < 4; ++n) start[n] = zone.velocity(n);
    zone.dynamic_step();
    const auto v = [&](int n) { return start[n]; };
    const double dt = zone.timestep();
    // Nodes 0 (0,0), 1 (1,0), 2 (0,1), 3 (1,1) of the 1×1 layered mesh.
    const double dvx_dx = v(1)[0] - v(0)[0], dvx_dz = v(2)[0] - v(0)[0];
    const double dvz_dx = v(1)[1] - v(0)[1], dvz_dz = v(2)[1] - v(0)[1];
    const InPlane de{dvx_dx * dt, dvz_dz * dt, 0.5 * (dvx_dz + dvz_dx) * dt};
    const auto result = material::update(model, element, material_strain(de), {});
    EXPECT_NE(result.info.status, material::Status::failed) << "step " << step;
    element = result.state;
    if (step >= compare_until_step) continue;
    const Sym3 diff = zone.effective_stress(0) - material::stress(element);
    out.max_error = std::max(out.max_error, diff.cwiseAbs().maxCoeff());
    out.max_stress = std::max(out.max_stress, material::stress(element).cwiseAbs().maxCoeff());
  }
  return out;
}

material::MaterialModel ottawa(bool sf) {
  material::SanisandSwitches switches;
  switches.sf = sf;
  return material::sanisand_from_table("ottawa-f65", {}, switches);
}

}  // namespace

TEST(SingleZone, ConstantVolumeSimpleShearMatchesElement) {
  const Sym3 s0 = 100e3 * Sym3::Identity();
  const auto r = compare(
      ottawa(false), s0, 0.607, {0, 1, 0, 0}, [](double) { return 1.0; }, 600, 2e-5, 600);
  EXPECT_LT(r.max_error, kIdentical * r.max_stress)
      << "max error " << r.max_error << " Pa of " << r.max_stress;
}

TEST(SingleZone, PlaneStrainCompressionAtConstantVolumeMatchesElement) {
  Sym3 s0 = 100e3 * Sym3::Identity();
  s0(0, 0) = s0(1, 1) = 50e3;  // K0-like start
  const auto r = compare(
      ottawa(false), s0, 0.607, {1, 0, 0, -1}, [](double) { return 1.0; }, 500, 2e-5, 500);
  EXPECT_LT(r.max_error, kIdentical * r.max_stress)
      << "max error " << r.max_error << " Pa of " << r.max_stress;
}

TEST(SingleZone, UndrainedCyclicShearSfMatchesElementToFirstReversalAndAfter) {
  // Constant-volume (undrained-equivalent) cyclic simple shear with SANISAND-Sf, 1.5 cycles,
  // up to the first reversal and over the whole path.
  const Sym3 s0 = 100e3 * Sym3::Identity();
  const auto triangle = [](double phase) {
    const double cycles = 1.5 * phase;
    const double f = cycles - std::floor(cycles);
    return (f < 0.25 || f >= 0.75) ? 1.0 : -1.0;
  };
  const int steps = 1500;
  const auto first =
      compare(ottawa(true), s0, 0.607, {0, 1, 0, 0}, triangle, steps, 2e-5, steps / 6);
  EXPECT_LT(first.max_error, kIdentical * first.max_stress) << first.max_error;
  const auto whole = compare(ottawa(true), s0, 0.607, {0, 1, 0, 0}, triangle, steps, 2e-5, steps);
  EXPECT_LT(whole.max_error, kIdentical * whole.max_stress) << whole.max_error;
}
