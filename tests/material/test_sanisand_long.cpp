// Long property runs (10^6 seeded cases): executable test_material_long, run by
// `make validate` (scripts/validate selects gtest names starting with "Long"); not in ctest.

#include <gtest/gtest.h>

#include <limits>

#include "material/sanisand_table.hpp"
#include "property_checks.hpp"

using namespace liquefy;
using namespace liquefy::material;
using namespace liquefy::material::testing;

namespace {
/// Option sets that predate the rotation bound name its absence.
constexpr double kNoRotationBound = std::numeric_limits<double>::infinity();
}  // namespace

TEST(LongSanisandProperties, RandomStatesAndIncrementsMillion) {
  const SanisandParams params = sanisand_from_table("ottawa-f65");
  const RobustnessTally tally = check_robustness(params, 1000000, 1e-2, 99,
                                                 {.substep_tolerance = 0.1,
                                                  .rotation_tolerance = kNoRotationBound,
                                                  .kernel = PlasticKernel::cutting_plane});
  EXPECT_LT(tally.failed, 1000) << "ok " << tally.ok << " unreliable " << tally.unreliable;
}

TEST(LongSanisandProperties, ObjectiveUnderRandomRotations200k) {
  check_objectivity(sanisand_from_table("toyoura"), 200000, 13);
}

// The same 10^6 cases with the midpoint kernel (docs/material.md, "Local error of a
// sub-increment, and the midpoint kernel").
TEST(LongSanisandProperties, MidpointKernelRandomStatesAndIncrementsMillion) {
  const SanisandParams params = sanisand_from_table("ottawa-f65");
  const RobustnessTally tally = check_robustness(params, 1000000, 1e-2, 99,
                                                 {.substep_tolerance = 0.1,
                                                  .rotation_tolerance = kNoRotationBound,
                                                  .kernel = PlasticKernel::midpoint});
  EXPECT_LT(tally.failed, 1000) << "ok " << tally.ok << " unreliable " << tally.unreliable;
}
