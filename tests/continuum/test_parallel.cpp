// OpenMP over zones and nodes must not change a single bit: every node gathers its zones'
// contributions in a fixed order and no thread adds into shared doubles.
#include <gtest/gtest.h>
#include <omp.h>

#include "continuum/model.hpp"
#include "material/sanisand_table.hpp"

using namespace liquefy;
using namespace liquefy::continuum;

namespace {
Model sloping_coupled_model() {
  LayeredMeshSpec spec{.x_min = 0, .x_max = 20, .zones_wide = 40, .z_base = 0};
  spec.layers.push_back({"sand", Polyline{{{0.0, 4.875}, {20.0, 3.125}}}, 8});
  Grid grid = layered_mesh(spec);
  Model model(std::move(grid));
  model.set_material("all", material::LinearElasticParams::from_moduli(622e6, 239e6), 0.607);
  model.set_density("all", 2030);
  model.set_permeability("all", 1.15e-4);
  model.fix("base", Axis::z);
  model.enable_fluid({});
  model.initialize_hydrostatic(5.375);
  model.fix_pore_pressure("surface", [](Point2 p) { return 9810.0 * (5.375 - p.z); });
  model.set_normal_pressure("surface", [](Point2 p) { return 9810.0 * (5.375 - p.z); });
  model.set_flow(true);
  auto motion = std::make_shared<TimeSeries>(integrate(ramped_sine({.amplitude = 1.9, .frequency = 5, .cycles = 4, .ramp_cycles = 1})));
  // A rigid container: base and side walls follow the input motion in x.
  for (const char* wall : {"base", "left", "right"}) model.prescribe_velocity(wall, Axis::x, motion);
  return model;
}

std::vector<double> run_with_threads(int threads) {
  omp_set_num_threads(threads);
  Model model = sloping_coupled_model();
  model.prepare_dynamic({.rayleigh_xi = 0.01, .rayleigh_frequency = 1.0});
  for (int i = 0; i < 300; ++i) model.dynamic_step();
  std::vector<double> out;
  for (int n = 0; n < model.node_count(); ++n) {
    out.push_back(model.displacement(n)[0]);
    out.push_back(model.velocity(n)[1]);
    out.push_back(model.pore_pressure(n));
  }
  for (int z = 0; z < model.zone_count(); ++z) out.push_back(model.effective_stress(z)(0, 2));
  return out;
}
}  // namespace

TEST(Parallel, ResultsDoNotDependOnThreadCount) {
  const int available = omp_get_max_threads();
  const auto one = run_with_threads(1);
  const auto two = run_with_threads(2);
  omp_set_num_threads(available);
  ASSERT_EQ(one.size(), two.size());
  double moved = 0;
  for (std::size_t i = 0; i < one.size(); ++i) {
    ASSERT_EQ(one[i], two[i]) << "entry " << i;
    moved = std::max(moved, std::abs(one[i]));
  }
  EXPECT_GT(moved, 0.0);
}
