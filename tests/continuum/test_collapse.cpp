// Mohr–Coulomb collapse against Prandtl's bearing capacity of a smooth strip footing on a
// weightless cohesive (φ = 0) soil: q_u = (2 + π) c.
#include <gtest/gtest.h>

#include <numbers>

#include "continuum/model.hpp"

using namespace liquefy;
using namespace liquefy::continuum;

namespace {
// The material requires φ > 0; at 0.01° Prandtl's N_c = (N_q − 1) cot φ differs from 2 + π
// by 0.03 %.
constexpr double kNearlyZeroFriction = 0.01;

/// Half model (symmetry at x = 0) of a footing of half-width 1 m; returns q(settlement).
std::vector<std::pair<double, double>> footing_curve(int zones_per_metre, double velocity,
                                                     long steps) {
  LayeredMeshSpec spec{.x_min = 0, .x_max = 4, .zones_wide = 4 * zones_per_metre, .z_base = 0};
  spec.layers.push_back({"clay", Polyline{{{0.0, 2.0}}}, 2 * zones_per_metre});
  Grid grid = layered_mesh(spec);
  grid.add_node_group_in_box("footing", {-1e-9, 2.0 - 1e-9}, {1.0 + 1e-9, 2.0 + 1e-9});
  Model model(std::move(grid));
  // Per-triangle states: a zone-averaged state (one constant stress per zone) leaves the
  // hourglass modes that the footing's concentrated load excites unresisted.
  model.set_zone_state(ZoneStateMode::triangles);
  const double c = 100e3;
  model.set_material(
      "all", material::MohrCoulombParams::make(200e6, 100e6, kNearlyZeroFriction, 0.0, c), 0.6);
  model.set_density("all", 2000);
  model.set_gravity(0.0);
  model.fix("base", Axis::x);
  model.fix("base", Axis::z);
  model.fix("left", Axis::x);
  model.fix("right", Axis::x);
  // Static mode runs with Δt = 1, so the history value is the settlement per step.
  model.prescribe_velocity(
      "footing", Axis::z, std::make_shared<TimeSeries>(TimeSeries{{0, 1}, {-velocity, -velocity}}));
  std::vector<std::pair<double, double>> curve;
  const auto& footing = model.grid().node_group("footing");
  for (long block = 0; block < steps / 500; ++block) {
    model.solve_static({.ratio_limit = 1e-30, .max_steps = 500});
    double load = 0;
    for (int n : footing) load -= model.reaction(n)[1];
    curve.emplace_back(-model.displacement(footing.front())[1], load / 1.0 / c);
  }
  return curve;
}
}  // namespace

TEST(Collapse, StripFootingConvergesToPrandtl) {
  // The collapse load of a mesh overestimates q_u by O(h); two meshes (h = 0.5, 0.25 m) and
  // Richardson extrapolation must land on Prandtl, each curve levelling off at collapse.
  const double prandtl = 2 + std::numbers::pi;
  const auto coarse = footing_curve(2, 2e-6, 8000);
  const auto fine = footing_curve(4, 2e-6, 8000);
  for (const auto* curve : {&coarse, &fine}) {
    const double last = curve->back().second;
    EXPECT_NEAR((*curve)[curve->size() * 3 / 4].second, last, 0.01 * last);  // plateau
    EXPECT_GT(last, prandtl);  // upper side, as displacement-based meshes are
  }
  const double q_coarse = coarse.back().second, q_fine = fine.back().second;
  EXPECT_LT(q_fine, q_coarse);
  const double extrapolated = 2 * q_fine - q_coarse;
  EXPECT_NEAR(extrapolated, prandtl, 0.03 * prandtl) << "coarse " << q_coarse << " fine " << q_fine;
}
