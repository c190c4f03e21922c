#include "material/linear_elastic.hpp"

#include <cmath>
#include <string>

#include "core/error.hpp"

namespace liquefy::material {
namespace {
void require_positive(const char* name, double value) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw input_error("must be a positive finite number",
                      {.key = name, .value = std::to_string(value), .allowed = "> 0"});
  }
}
}  // namespace

LinearElasticParams LinearElasticParams::from_moduli(double bulk_modulus, double shear_modulus) {
  require_positive("K", bulk_modulus);
  require_positive("G", shear_modulus);
  return {bulk_modulus, shear_modulus};
}

LinearElasticParams LinearElasticParams::from_young(double young_modulus, double poisson_ratio) {
  require_positive("E", young_modulus);
  if (!(poisson_ratio > -1.0 && poisson_ratio < 0.5)) {
    throw input_error(
        "Poisson's ratio out of range",
        {.key = "nu", .value = std::to_string(poisson_ratio), .allowed = "(-1, 0.5)"});
  }
  return from_moduli(young_modulus / (3.0 * (1.0 - 2.0 * poisson_ratio)),
                     young_modulus / (2.0 * (1.0 + poisson_ratio)));
}

double LinearElasticParams::poisson_ratio() const {
  return (3.0 * bulk_modulus - 2.0 * shear_modulus) / (2.0 * (3.0 * bulk_modulus + shear_modulus));
}

Mat6 elastic_stiffness(double bulk_modulus, double shear_modulus) {
  Mat6 d = Mat6::Zero();
  const double lambda = bulk_modulus - 2.0 / 3.0 * shear_modulus;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) d(i, j) = lambda;
    d(i, i) += 2.0 * shear_modulus;
    d(i + 3, i + 3) = shear_modulus;  // acts on engineering shear strain
  }
  return d;
}

UpdateResult<LinearElasticState> update(const LinearElasticParams& params,
                                        const LinearElasticState& start,
                                        const Sym3& strain_increment,
                                        const IntegrationOptions& options) {
  UpdateResult<LinearElasticState> result{start, {}, Mat6::Zero()};
  const double volumetric = strain_increment.trace();
  const Sym3 deviatoric = tensor::deviator(strain_increment);
  result.state.stress +=
      params.bulk_modulus * volumetric * Sym3::Identity() + 2.0 * params.shear_modulus * deviatoric;
  result.state.void_ratio = (1.0 + start.void_ratio) * std::exp(-volumetric) - 1.0;
  if (options.tangent != TangentKind::none) {
    result.tangent = elastic_stiffness(params.bulk_modulus, params.shear_modulus);
  }
  return result;
}

}  // namespace liquefy::material
