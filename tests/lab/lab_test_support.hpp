#pragma once
// Shared fixtures: a linear elastic specimen has closed-form answers for every control mode.

#include "lab/protocol.hpp"
#include "material/linear_elastic.hpp"

namespace liquefy::lab::testing {

inline constexpr double kBulk = 80e6;
inline constexpr double kShear = 45e6;

inline material::MaterialModel elastic_model() {
  return material::LinearElasticParams::from_moduli(kBulk, kShear);
}

inline material::MaterialState elastic_state(const Sym3& stress) {
  return material::initial_state(elastic_model(), stress, 0.7);
}

inline Sym3 isotropic(double p) {
  return p * Sym3::Identity();
}

inline LabTest elastic_test(const Sym3& stress) {
  LabTest test{elastic_model(), stress, 0.7, {}, {}, {}};
  return test;
}

inline double young() {
  return 9.0 * kBulk * kShear / (3.0 * kBulk + kShear);
}
inline double poisson() {
  return (3.0 * kBulk - 2.0 * kShear) / (2.0 * (3.0 * kBulk + kShear));
}

}  // namespace liquefy::lab::testing
