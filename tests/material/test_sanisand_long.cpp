// Long property runs (10^6 seeded cases): executable test_material_long, run by
// `make validate` (scripts/validate selects gtest names starting with "Long"); not in ctest.

#include <gtest/gtest.h>

#include <limits>

#include "material/sanisand_table.hpp"
#include "property_checks.hpp"

using namespace liquefy;
using namespace liquefy::material;
using namespace liquefy::material::testing;

TEST(LongSanisandProperties, RandomStatesAndIncrementsMillion) {
  const SanisandParams params = sanisand_from_table("ottawa-f65");
  const RobustnessTally tally =
      check_robustness(params, 1000000, 1e-2, 99, coarse_options(PlasticKernel::cutting_plane));
  EXPECT_LT(tally.failed, 1000) << tally;
}

TEST(LongSanisandProperties, ObjectiveUnderRandomRotations200k) {
  check_objectivity(sanisand_from_table("toyoura"), 200000, 13);
}

// The same 10^6 cases with the midpoint kernel (docs/material.md, "Local error of a
// sub-increment, and the midpoint kernel").
TEST(LongSanisandProperties, MidpointKernelRandomStatesAndIncrementsMillion) {
  const SanisandParams params = sanisand_from_table("ottawa-f65");
  const RobustnessTally tally =
      check_robustness(params, 1000000, 1e-2, 99, coarse_options(PlasticKernel::midpoint));
  EXPECT_LT(tally.failed, 1000) << tally;
}
