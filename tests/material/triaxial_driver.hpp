#pragma once
// A tiny axisymmetric element-test driver for the unit tests (z axial, x = y lateral):
// strain-controlled axial steps with the lateral stress held (drained) by Newton iterations on
// the update's tangent, or at constant volume (undrained). The full mixed-control lab is the
// lab module's job; this only exists so model tests need no other module.

#include <cmath>

#include "material/material.hpp"

namespace liquefy::material::testing {

struct TriaxialStep {
  MaterialState state;
  UpdateInfo info;
  double axial_strain = 0.0;
  double volumetric_strain = 0.0;
};

inline double p_of(const MaterialState& s) {
  return tensor::mean(stress(s));
}
/// Signed q = σ_zz − σ_xx (positive in compression).
inline double q_of(const MaterialState& s) {
  const Sym3 sigma = stress(s);
  return sigma(2, 2) - sigma(0, 0);
}

/// One drained step: axial d_axial, lateral strain found so σ_xx stays at `lateral_stress`.
inline TriaxialStep drained_step(const MaterialModel& model, const TriaxialStep& start,
                                 double d_axial, double lateral_stress,
                                 IntegrationOptions options = {}) {
  options.tangent = TangentKind::elastoplastic;
  double lateral = -0.3 * d_axial;
  MaterialUpdate result;
  for (int iteration = 0; iteration < 25; ++iteration) {
    const Sym3 d_eps = tensor::from_components(lateral, lateral, d_axial, 0, 0, 0);
    result = update(model, start.state, d_eps, options);
    const double residual = stress(result.state)(0, 0) - lateral_stress;
    if (std::abs(residual) < 1e-7 * std::max(1.0, std::abs(lateral_stress))) break;
    const double slope = result.tangent(0, 0) + result.tangent(0, 1);
    lateral -= residual / slope;
  }
  return {result.state, result.info, start.axial_strain + d_axial,
          start.volumetric_strain + d_axial + 2.0 * lateral};
}

/// One undrained (constant-volume) step.
inline TriaxialStep undrained_step(const MaterialModel& model, const TriaxialStep& start,
                                   double d_axial, const IntegrationOptions& options = {}) {
  const Sym3 d_eps = tensor::from_components(-0.5 * d_axial, -0.5 * d_axial, d_axial, 0, 0, 0);
  const MaterialUpdate result = update(model, start.state, d_eps, options);
  return {result.state, result.info, start.axial_strain + d_axial, start.volumetric_strain};
}

inline Sym3 isotropic(double p) {
  return p * Sym3::Identity();
}

}  // namespace liquefy::material::testing
