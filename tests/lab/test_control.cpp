// Every control mode against linear elasticity's closed forms, and contradictory controls.
#include <gtest/gtest.h>

#include "core/error.hpp"
#include "lab/control.hpp"
#include "lab_test_support.hpp"

namespace liquefy::lab {
namespace {

using testing::elastic_model;
using testing::elastic_state;
using testing::isotropic;
using testing::kBulk;
using testing::kShear;

StepSolution solve(const std::vector<Condition>& conditions,
                   const Sym3& stress = isotropic(100e3)) {
  return solve_step(elastic_model(), elastic_state(stress), StepControl(conditions), Voigt6::Zero(),
                    {}, {});
}

Voigt6 stress_change(const StepSolution& s, const Sym3& start) {
  return tensor::to_voigt_stress(material::stress(s.state)) - tensor::to_voigt_stress(start);
}

TEST(LabControl, DrainedTriaxialFollowsYoungsModulusAndPoissonRatio) {
  const double d = 1e-4;
  const auto s = solve({stress_component(0, 0), stress_component(1, 0), strain_component(2, d),
                        strain_component(3, 0), strain_component(4, 0), strain_component(5, 0)});
  ASSERT_TRUE(s.converged) << s.failure;
  const Voigt6 ds = stress_change(s, isotropic(100e3));
  EXPECT_NEAR(ds(2), testing::young() * d, 1e-6 * testing::young() * d);
  EXPECT_NEAR(ds(0), 0.0, 1e-3);
  EXPECT_NEAR(ds(1), 0.0, 1e-3);
  EXPECT_NEAR(s.strain_increment(0), -testing::poisson() * d, 1e-12);
  EXPECT_NEAR(s.strain_increment(1), s.strain_increment(0), 1e-15);
  EXPECT_LE(s.iterations, 3);  // a linear material converges in one Newton correction
}

TEST(LabControl, UndrainedTriaxialKeepsVolumeAndMeanStress) {
  const double d = 2e-4;
  const auto s = solve({equal_lateral_strain(), constant_volume(), strain_component(2, d),
                        strain_component(3, 0), strain_component(4, 0), strain_component(5, 0)});
  ASSERT_TRUE(s.converged);
  EXPECT_TRUE(StepControl({equal_lateral_strain(), constant_volume(), strain_component(2, d),
                           strain_component(3, 0), strain_component(4, 0), strain_component(5, 0)})
                  .all_strain());
  EXPECT_NEAR(s.strain_increment(0), -d / 2, 1e-18);
  EXPECT_NEAR(s.strain_increment.head<3>().sum(), 0.0, 1e-18);
  const Voigt6 ds = stress_change(s, isotropic(100e3));
  EXPECT_NEAR(ds.head<3>().mean(), 0.0, 1e-6);
  EXPECT_NEAR(ds(2) - ds(0), 3.0 * kShear * d, 1e-6);
}

TEST(LabControl, SimpleShearChangesOnlyTheShearStress) {
  const double d = 1e-4;
  const Sym3 k0 = tensor::from_components(51e3, 51e3, 102e3, 0, 0, 0);
  const auto s = solve({strain_component(0, 0), strain_component(1, 0), strain_component(2, 0),
                        strain_component(3, 0), strain_component(4, 0), strain_component(5, d)},
                       k0);
  const Voigt6 ds = stress_change(s, k0);
  EXPECT_NEAR(ds(5), kShear * d, 1e-9);
  EXPECT_NEAR(ds.head<5>().norm(), 0.0, 1e-9);
}

TEST(LabControl, UndrainedTorsionHoldsDeviatoricNormalStresses) {
  const double d = 1e-4;
  const Sym3 start = tensor::from_components(60e3, 70e3, 90e3, 0, 0, 0);
  const auto s = solve({deviatoric_stress_held(0), deviatoric_stress_held(1), constant_volume(),
                        strain_component(3, 0), strain_component(4, 0), strain_component(5, d)},
                       start);
  ASSERT_TRUE(s.converged);
  const Voigt6 ds = stress_change(s, start);
  EXPECT_NEAR(ds(5), kShear * d, 1e-6);
  EXPECT_NEAR(ds.head<3>().norm(), 0.0, 1e-6);
  EXPECT_NEAR(s.strain_increment.head<3>().sum(), 0.0, 1e-15);
}

TEST(LabControl, OedometricStressControlFollowsConstrainedModulus) {
  const double dsv = 5e3;
  const auto s = solve({strain_component(0, 0), strain_component(1, 0), stress_component(2, dsv),
                        strain_component(3, 0), strain_component(4, 0), stress_component(5, -1e3)});
  ASSERT_TRUE(s.converged);
  const double constrained = kBulk + 4.0 / 3.0 * kShear;
  EXPECT_NEAR(s.strain_increment(2), dsv / constrained, 1e-14);
  EXPECT_NEAR(s.strain_increment(5), -1e3 / kShear, 1e-14);
  const Voigt6 ds = stress_change(s, isotropic(100e3));
  EXPECT_NEAR(ds(0), (kBulk - 2.0 / 3.0 * kShear) * dsv / constrained, 1e-3);
}

TEST(LabControl, ComponentBothStrainAndStressControlledIsRejected) {
  try {
    StepControl({strain_component(0, 0), stress_component(0, 0), strain_component(2, 1e-5),
                 strain_component(3, 0), strain_component(4, 0), strain_component(5, 0)});
    FAIL() << "contradictory controls accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::input);
    EXPECT_NE(e.context().value.find("strain xx"), std::string::npos);
    EXPECT_NE(e.context().value.find("stress xx"), std::string::npos);
  }
}

TEST(LabControl, UndrainedWithAllNormalStressesPrescribedIsRejected) {
  EXPECT_THROW(
      StepControl({stress_component(0, 0), stress_component(1, 0), stress_component(2, 1e3),
                   constant_volume(), strain_component(3, 0), strain_component(4, 0)}),
      Error);
  EXPECT_THROW(StepControl({strain_component(0, 0), strain_component(1, 0)}), Error);
}

TEST(LabControl, ScaledControlReversesTheStep) {
  const StepControl forward({equal_lateral_strain(), constant_volume(), strain_component(2, 1e-5),
                             strain_component(3, 0), strain_component(4, 0),
                             strain_component(5, 0)});
  const StepControl back = forward.scaled(-1.0);
  EXPECT_DOUBLE_EQ(back.direct_strain()(2), -1e-5);
  EXPECT_DOUBLE_EQ(back.direct_strain()(0), 0.5e-5);
}

}  // namespace
}  // namespace liquefy::lab
