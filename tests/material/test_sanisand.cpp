#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "material/material.hpp"
#include "material/sanisand_table.hpp"
#include "triaxial_driver.hpp"

using namespace liquefy;
using namespace liquefy::material;
using namespace liquefy::material::testing;

namespace {
SanisandParams reference(std::string_view preset) {
  return sanisand_from_table(preset, {}, {.sf = false});
}
}  // namespace

TEST(SanisandElastic, VolumetricStepFollowsClosedFormSqrtLaw) {
  const SanisandParams params = reference("toyoura-dm04");
  const double p0 = 100e3;
  const double e0 = 0.8;
  const SanisandState start = sanisand_initial_state(params, isotropic(p0), e0);
  const double d_ev = 2e-4;  // isotropic compression stays on the cone's axis: elastic
  // One sub-increment: the closed form holds at the sub-increment's start void ratio.
  const auto result = update(params, start, (d_ev / 3.0) * Sym3::Identity(),
                             {.substep_tolerance = std::numeric_limits<double>::infinity()});
  ASSERT_EQ(result.info.status, Status::ok);
  EXPECT_FALSE(result.info.plastic);
  const double k0 = (1.0 + params.nu) / (3.0 * (1.0 - 2.0 * params.nu)) * params.G0 *
                    std::sqrt(params.p_at) * std::pow(2.97 - e0, 2) / (1.0 + e0);
  const double expected = std::pow(std::sqrt(p0) + k0 * d_ev, 2);
  EXPECT_NEAR(tensor::mean(result.state.stress), expected, 1e-9 * expected);
  EXPECT_NEAR(result.state.void_ratio, (1 + e0) * std::exp(-d_ev) - 1, 1e-15);
}

TEST(SanisandElastic, ShearAtConstantVolumeIsTwoGTimesStrain) {
  const SanisandParams params = reference("toyoura-dm04");
  const double p0 = 100e3, e0 = 0.8;
  const SanisandState start = sanisand_initial_state(params, isotropic(p0), e0);
  const double gamma = 1e-6;  // well inside the cone (m p = 1 kPa)
  const auto result = update(params, start, tensor::from_components(0, 0, 0, gamma / 2, 0, 0), {});
  EXPECT_FALSE(result.info.plastic);
  const double G = shear_modulus_coefficient(params, e0) * std::sqrt(p0);
  EXPECT_NEAR(result.state.stress(0, 1), G * gamma, 1e-9 * G * gamma);
  EXPECT_NEAR(tensor::mean(result.state.stress), p0, 1e-9);
}

/// Drained triaxial at constant lateral stress to |ε_a| = 40 %; returns the stress ratio,
/// ψ and the dilatancy rate dε_v/dε_a over the last 1 % of axial strain.
struct CriticalCheck {
  double stress_ratio, psi, dilatancy_rate;
};
CriticalCheck drained_to_large_strain(const MaterialModel& model, double e0, double d_axial) {
  TriaxialStep step{initial_state(model, isotropic(100e3), e0), {}, 0, 0};
  const int steps = static_cast<int>(std::lround(0.4 / std::abs(d_axial)));
  double volumetric_before = 0.0;
  for (int i = 0; i < steps; ++i) {
    if (i == steps - 100) volumetric_before = step.volumetric_strain;
    step = drained_step(model, step, d_axial, 100e3);
    EXPECT_NE(step.info.status, Status::failed) << "step " << i;
    if (step.info.status == Status::failed) break;
  }
  return {q_of(step.state) / p_of(step.state), *state_variable(model, step.state, "psi"),
          (step.volumetric_strain - volumetric_before) / (100 * d_axial)};
}

TEST(SanisandTriaxial, DrainedCompressionReachesCriticalState) {
  const MaterialModel model = reference("toyoura-dm04");
  const auto& params = std::get<SanisandParams>(model);
  const CriticalCheck dense = drained_to_large_strain(model, 0.833, 1e-4);
  EXPECT_NEAR(dense.stress_ratio, params.M, 0.01 * params.M);
  EXPECT_NEAR(dense.psi, 0.0, 0.005);
  EXPECT_NEAR(dense.dilatancy_rate, 0.0, 0.03);
  const CriticalCheck loose = drained_to_large_strain(model, 0.95, 1e-4);
  EXPECT_NEAR(loose.stress_ratio, params.M, 0.01 * params.M);
  EXPECT_NEAR(loose.psi, 0.0, 0.005);
  EXPECT_NEAR(loose.dilatancy_rate, 0.0, 0.03);
}

TEST(SanisandTriaxial, DrainedExtensionReachesExtensionCriticalRatio) {
  const MaterialModel model = reference("toyoura-dm04");
  const auto& params = std::get<SanisandParams>(model);
  const CriticalCheck dense = drained_to_large_strain(model, 0.833, -1e-4);
  EXPECT_NEAR(dense.stress_ratio, -params.c * params.M, 0.01 * params.M);
  // Extension approaches critical state more slowly (ψ0 ≈ −0.09 at the start).
  EXPECT_NEAR(dense.psi, 0.0, 0.015);
  EXPECT_NEAR(dense.dilatancy_rate, 0.0, 0.05);
}
