#pragma once
// Seeded random SANISAND states and increments for the property tests.

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "material/sanisand.hpp"

namespace liquefy::material::testing {

inline Sym3 random_deviator(std::mt19937_64& rng, double norm) {
  std::normal_distribution<double> normal;
  Sym3 a = tensor::from_components(normal(rng), normal(rng), normal(rng), normal(rng), normal(rng),
                                   normal(rng));
  a = tensor::deviator(a);
  return a * (norm / tensor::norm(a));
}

/// A state inside the yield surface and well inside the bounding surface, with every
/// internal variable populated (α_in behind α, z, l, p_in).
inline SanisandState random_state(const SanisandParams& params, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double sqrt23 = std::sqrt(2.0 / 3.0);
  SanisandState s;
  const double p = std::exp(std::log(2e3) + unit(rng) * std::log(300.0));  // 2 kPa .. 600 kPa
  s.void_ratio = params.e_min + unit(rng) * (params.e_max - params.e_min);
  s.alpha = random_deviator(rng, unit(rng) * 0.6 * sqrt23 * params.c * params.M);
  s.alpha_in = s.alpha - random_deviator(rng, 0.3 * unit(rng));
  s.alpha_in_previous = s.alpha - random_deviator(rng, 0.3 * unit(rng));
  const Sym3 r = s.alpha + random_deviator(rng, unit(rng) * sqrt23 * params.m);
  s.stress = p * (r + Sym3::Identity());
  s.fabric = random_deviator(rng, unit(rng) * 0.5 * params.z_max);
  s.p_in = p * (0.5 + unit(rng));
  s.eq_plastic_strain = 2e-4 * unit(rng);
  s.liquefaction_factor = params.sf ? unit(rng) : 0.0;
  return s;
}

inline Sym3 random_increment(std::mt19937_64& rng, double max_component) {
  std::uniform_real_distribution<double> u(-max_component, max_component);
  return tensor::from_components(u(rng), u(rng), u(rng), u(rng), u(rng), u(rng));
}

inline Sym3 random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  Eigen::Quaterniond q(normal(rng), normal(rng), normal(rng), normal(rng));
  q.normalize();
  return q.toRotationMatrix();
}

}  // namespace liquefy::material::testing
