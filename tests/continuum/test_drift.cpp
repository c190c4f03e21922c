// Mixed-discretization pressure averaging: the mean stress of the two triangles of an overlay
// is replaced by their area-weighted mean after the material update, and a state pushed
// outside its yield surface is returned by material::drift_correct.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>

#include "continuum/model.hpp"
#include "material/sanisand_table.hpp"

using namespace liquefy;
using namespace liquefy::continuum;

namespace {

// The LEAP sloping mesh (40 × 8 zones: above the serial threshold, so two threads really
// split the loops), geostatic, dry, shaken without a ramp so zones yield within 150 steps.
Model shaken_slope(const material::MaterialModel& sand, bool averaging, double amplitude_g = 0.3) {
  LayeredMeshSpec spec{.x_min = 0, .x_max = 20, .zones_wide = 40, .z_base = 0};
  spec.layers.push_back({"sand", Polyline{{{0.0, 4.875}, {20.0, 3.125}}}, 8});
  Model model(layered_mesh(spec));
  model.set_zone_state(ZoneStateMode::triangles);
  model.set_pressure_averaging(averaging);
  model.set_density("all", 1658);
  model.fix("base", Axis::z);
  model.set_material("all", sand, 0.607, 2e3 * Sym3::Identity());
  for (int z = 0; z < model.zone_count(); ++z) {
    const Point2 c = model.grid().zone_centroid(z);
    const double sv = std::max(1658 * 9.81 * (4.875 - 1.75 * c.x / 20 - c.z), 2e3);
    model.set_zone_stress(z, tensor::from_components(0.5 * sv, 0.5 * sv, sv, 0, 0, 0), 0.607);
  }
  auto motion = std::make_shared<TimeSeries>(integrate(ramped_sine(
      {.amplitude = amplitude_g * 9.81, .frequency = 5, .cycles = 4, .ramp_cycles = 0})));
  for (const char* wall : {"base", "left", "right"})
    model.prescribe_velocity(wall, Axis::x, motion);
  model.prepare_dynamic({.rayleigh_xi = 0.01, .rayleigh_frequency = 1.0});
  return model;
}

material::MaterialModel sanisand_sf() {
  material::SanisandSwitches switches;
  switches.sf = true;
  return material::sanisand_from_table("ottawa-f65", {}, switches);
}

double worst_yield_ratio(const Model& model) {
  double worst = -1e300;
  for (int z = 0; z < model.zone_count(); ++z) {
    for (int t = 0; t < 4; ++t) {
      const auto ratio =
          material::yield_function_ratio(model.zone_model(z), model.triangle_state(z, t));
      worst = std::max(worst, ratio.value());
    }
  }
  return worst;
}

constexpr int kSteps = 150;
constexpr double kYieldTolerance = 1e-9;  // IntegrationOptions::yield_tolerance (ε_f)

}  // namespace

TEST(PressureAveraging, SanisandTrianglesStayOnOrInsideTheYieldSurface) {
  Model model = shaken_slope(sanisand_sf(), true);
  for (int i = 0; i < kSteps; ++i) model.dynamic_step();
  // The test must exercise the correction: averaged states left the surface and came back.
  EXPECT_GT(model.drift_corrections(), 0u);
  EXPECT_EQ(model.drift_fallbacks(), 0u);
  EXPECT_LE(worst_yield_ratio(model), 10 * kYieldTolerance);
}

// ψ > 0: with ψ = 0 the plastic flow is isochoric and the pressures of an overlay never part.
// 1 g: the geostatic K0 = 0.5 field only yields under strong shaking.
TEST(PressureAveraging, MohrCoulombTrianglesStayOnOrInsideTheYieldSurface) {
  Model model =
      shaken_slope(material::MohrCoulombParams::make(622e6, 239e6, 31.0, 10.0, 0.0), true, 1.0);
  for (int i = 0; i < kSteps; ++i) model.dynamic_step();
  EXPECT_GT(model.drift_corrections(), 0u);
  EXPECT_EQ(model.drift_fallbacks(), 0u);
  EXPECT_LE(worst_yield_ratio(model), 1e-8);
}

TEST(PressureAveraging, SanisandResultsDoNotDependOnThreadCount) {
  const int available = omp_get_max_threads();
  std::vector<std::vector<double>> runs;
  for (int threads : {1, 2}) {
    omp_set_num_threads(threads);
    Model model = shaken_slope(sanisand_sf(), true);
    for (int i = 0; i < 100; ++i) model.dynamic_step();
    std::vector<double> out;
    for (int n = 0; n < model.node_count(); ++n) out.push_back(model.velocity(n)[0]);
    for (int z = 0; z < model.zone_count(); ++z) {
      for (int t = 0; t < 4; ++t) out.push_back(material::stress(model.triangle_state(z, t))(0, 2));
    }
    runs.push_back(std::move(out));
  }
  omp_set_num_threads(available);
  ASSERT_EQ(runs[0].size(), runs[1].size());
  for (std::size_t i = 0; i < runs[0].size(); ++i)
    ASSERT_EQ(runs[0][i], runs[1][i]) << "entry " << i;
}
