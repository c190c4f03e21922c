// Porosity update of the pore storage within a stage: an undrained zone compressed by 1 %
// follows the closed-form pressure of incompressible grains with the porosity that the
// void ratio reaches, not the one of the stage start.
#include <gtest/gtest.h>

#include <cmath>

#include "continuum/model.hpp"

using namespace liquefy;
using namespace liquefy::continuum;

namespace {
constexpr double kWater = 2.2e7;  // a soft fluid, so 1 % compression stays a moderate pressure
constexpr double kVoidRatio = 0.6;

// One square zone, no gravity, lateral walls, base fixed, top pushed down at constant speed.
double undrained_pressure(bool porosity_update, double& volumetric_strain) {
  LayeredMeshSpec spec{.x_min = 0, .x_max = 1, .zones_wide = 1, .z_base = 0};
  spec.layers.push_back({"soil", Polyline{{{0.0, 1.0}}}, 1});
  Model model(layered_mesh(spec));
  model.set_gravity(0.0);
  model.set_material("all", material::LinearElasticParams::from_moduli(50e6, 30e6), kVoidRatio);
  model.set_density("all", 2000);
  model.set_permeability("all", 1e-4);
  model.fix("base", Axis::x);
  model.fix("base", Axis::z);
  model.fix("left", Axis::x);
  model.fix("right", Axis::x);
  model.fix("surface", Axis::x);
  auto push = std::make_shared<TimeSeries>(TimeSeries{{0.0, 1e9}, {-0.01, -0.01}});
  model.prescribe_velocity("surface", Axis::z, push);
  model.enable_fluid({.water_bulk_modulus = kWater});
  model.set_flow(false);
  model.set_porosity_update(porosity_update);
  model.run_dynamic(1.0, {.local_damping = 0.8});   // 1 % at 0.01 m/s over 1 m
  volumetric_strain = -model.volumetric_strain(0);  // tension positive here
  return model.pore_pressure(0);
}

// u(ε) = −K_w ∫ dε/n(ε) with 1 + e = (1 + e₀) exp(ε) (ε tension positive), n = e/(1+e):
// ∫ dε/(1 − c e^{−ε}) = ln(e^ε − c) − ln(1 − c), c = 1/(1 + e₀).
double closed_form(double eps) {
  const double c = 1.0 / (1.0 + kVoidRatio);
  return -kWater * (std::log(std::exp(eps) - c) - std::log(1.0 - c));
}
}  // namespace

TEST(Porosity, UndrainedPressureFollowsTheUpdatedPorosity) {
  double eps = 0.0;
  const double updated = undrained_pressure(true, eps);
  ASSERT_NEAR(eps, -0.01, 2e-4);
  const double exact = closed_form(eps);
  // The start porosity would miss by about half the porosity change (≈ 0.9 % here).
  const double fixed_porosity = -kWater * eps * (1.0 + kVoidRatio) / kVoidRatio;
  EXPECT_GT(std::abs(fixed_porosity - exact) / exact, 4e-3);
  EXPECT_NEAR(updated / exact, 1.0, 5e-4);
  double eps_off = 0.0;
  const double frozen = undrained_pressure(false, eps_off);
  EXPECT_NEAR(frozen / (-kWater * eps_off * (1.0 + kVoidRatio) / kVoidRatio), 1.0, 5e-4);
}
