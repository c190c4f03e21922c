// Property tests over seeded random states and increments (the contract of an update,
// docs/material.md). The default run uses 10^4 cases; test_sanisand_long.cpp repeats them with 10^6
// in the executable test_material_long, which `make validate` runs and ctest does not.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "material/sanisand_table.hpp"
#include "property_checks.hpp"

using namespace liquefy;
using namespace liquefy::material;
using namespace liquefy::material::testing;

// Increments up to 1 % need ~10^4 sub-increments each at ε_s = 1e-3, so the 10^4-case run
// uses ε_s = 0.1 (the integrator's halving and fall-backs are what is exercised) and a few
// hundred cases run with the default options.
TEST(SanisandProperties, RandomStatesAndIncrementsStayFiniteAndAdmissible) {
  const SanisandParams params = sanisand_from_table("ottawa-f65");
  const RobustnessTally tally =
      check_robustness(params, 10000, 1e-2, 20261213, coarse_options(PlasticKernel::cutting_plane));
  EXPECT_LE(tally.failed, 10) << tally;
}

TEST(SanisandProperties, RandomOnePercentIncrementsWithDefaultOptions) {
  const SanisandParams params = sanisand_from_table("ottawa-f65");
  const RobustnessTally tally = check_robustness(params, 200, 1e-2, 5);
  EXPECT_EQ(tally.failed, 0) << tally;
  // The cutting plane at the source's ε_s 1e-3 (floor 0.03 p_at).
  const RobustnessTally cutting_plane = check_robustness(params, 200, 1e-2, 5,
                                                         {.substep_tolerance = 1e-3,
                                                          .substep_floor_ratio = 0.03,
                                                          .rotation_tolerance = kNoRotationBound,
                                                          .kernel = PlasticKernel::cutting_plane});
  EXPECT_EQ(cutting_plane.failed, 0) << cutting_plane;
}

TEST(SanisandProperties, WithoutSubsteppingFailuresAreReportedNotHidden) {
  const SanisandParams params = sanisand_from_table("toyoura-dm04");
  const RobustnessTally tally =
      check_robustness(params, 2000, 1e-2, 17,
                       {.substep_tolerance = std::numeric_limits<double>::infinity(),
                        .kernel = PlasticKernel::cutting_plane});
  EXPECT_LT(tally.failed, 20) << tally;
}

TEST(SanisandProperties, SmallRandomIncrementsNeverFail) {
  const SanisandParams params = sanisand_from_table("toyoura-dm04");
  const RobustnessTally tally = check_robustness(params, 10000, 1e-4, 7);
  EXPECT_EQ(tally.failed, 0);
  const RobustnessTally cutting_plane = check_robustness(params, 10000, 1e-4, 7,
                                                         {.substep_tolerance = 1e-3,
                                                          .substep_floor_ratio = 0.03,
                                                          .rotation_tolerance = kNoRotationBound,
                                                          .kernel = PlasticKernel::cutting_plane});
  EXPECT_EQ(cutting_plane.failed, 0);
}

TEST(SanisandProperties, ObjectiveUnderRandomRotations) {
  check_objectivity(sanisand_from_table("toyoura"), 2000, 11);
  check_objectivity(sanisand_from_table("toyoura-dm04"), 2000, 12);
}

// The midpoint kernel under the same contract (f ≤ ε_f p, no NaN, p > 0, failure = start
// state), at the ε_s it is benchmarked with and without sub-stepping (where its midpoint pass
// meets the large rotations at which it hands the sub-increment back to the cutting plane).
TEST(SanisandProperties, MidpointKernelRandomStatesAndIncrements) {
  const SanisandParams params = sanisand_from_table("ottawa-f65");
  const RobustnessTally coarse =
      check_robustness(params, 5000, 1e-2, 20261214, coarse_options(PlasticKernel::midpoint));
  EXPECT_LE(coarse.failed, 5) << coarse;
  const RobustnessTally small = check_robustness(sanisand_from_table("toyoura-dm04"), 5000, 1e-4, 8,
                                                 {.substep_tolerance = 3e-3,
                                                  .rotation_tolerance = kNoRotationBound,
                                                  .kernel = PlasticKernel::midpoint});
  EXPECT_EQ(small.failed, 0) << small;
}

// The relaxed-direction midpoint kernel under the same contract, with coarse sub-increments
// (rotations of n of several cone radii per sub-increment, where its closed-form direction is
// furthest from the cone's actual path) and at the rule it is chosen with.
TEST(SanisandProperties, RelaxedKernelRandomStatesAndIncrements) {
  const SanisandParams params = sanisand_from_table("ottawa-f65");
  const RobustnessTally coarse = check_robustness(params, 5000, 1e-2, 20261215,
                                                  coarse_options(PlasticKernel::relaxed_midpoint));
  EXPECT_LE(coarse.failed, 5) << coarse;
  const RobustnessTally small = check_robustness(sanisand_from_table("toyoura-dm04"), 5000, 1e-4, 9,
                                                 {.substep_tolerance = 2e-2,
                                                  .rotation_tolerance = 0.3,
                                                  .kernel = PlasticKernel::relaxed_midpoint});
  EXPECT_EQ(small.failed, 0) << small;
}
