#pragma once
// Isotropic linear elasticity: staged construction, verification problems, and the
// simplest model every solver can be tested with.

#include "material/update.hpp"

namespace liquefy::material {

struct LinearElasticParams {
  double bulk_modulus;   ///< K [Pa]
  double shear_modulus;  ///< G [Pa]

  /// Validated construction; throws an input error naming the parameter.
  static LinearElasticParams from_moduli(double bulk_modulus, double shear_modulus);
  static LinearElasticParams from_young(double young_modulus, double poisson_ratio);
  double poisson_ratio() const;
};

struct LinearElasticState {
  Sym3 stress = Sym3::Zero();  ///< effective stress, compression positive [Pa]
  double void_ratio = 0.0;
  bool operator==(const LinearElasticState&) const = default;
};

Mat6 elastic_stiffness(double bulk_modulus, double shear_modulus);

UpdateResult<LinearElasticState> update(const LinearElasticParams& params,
                                        const LinearElasticState& start,
                                        const Sym3& strain_increment,
                                        const IntegrationOptions& options);

}  // namespace liquefy::material
