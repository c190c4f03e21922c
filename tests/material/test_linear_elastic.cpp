#include <gtest/gtest.h>

#include "core/error.hpp"
#include "material/material.hpp"

using namespace liquefy;
using namespace liquefy::material;

TEST(LinearElastic, UniaxialStrainMatchesOedometricModulus) {
  const auto params = LinearElasticParams::from_young(100e6, 0.25);
  const MaterialModel model = params;
  const MaterialState start = initial_state(model, Sym3::Zero(), 0.6);
  const Sym3 d_eps = tensor::from_components(0, 0, 1e-4, 0, 0, 0);
  const auto result = update(model, start, d_eps, {.tangent = TangentKind::elastic});
  const double constrained = params.bulk_modulus + 4.0 / 3.0 * params.shear_modulus;
  EXPECT_NEAR(stress(result.state)(2, 2), constrained * 1e-4, 1e-6);
  EXPECT_NEAR(params.poisson_ratio(), 0.25, 1e-14);
  EXPECT_NEAR(result.tangent(2, 2), constrained, 1e-6);
  EXPECT_NEAR(void_ratio(result.state), 1.6 * std::exp(-1e-4) - 1.0, 1e-15);
  EXPECT_EQ(result.info.status, Status::ok);
}

TEST(LinearElastic, RejectsBadParameters) {
  EXPECT_THROW(LinearElasticParams::from_young(1e6, 0.5), Error);
  EXPECT_THROW(LinearElasticParams::from_moduli(-1, 1), Error);
}
