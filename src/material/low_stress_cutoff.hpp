#pragma once
// The low-stress cut-off of the integrator (docs/material.md, (M32)): the one
// place that decides what happens when a step would take the mean effective stress below
// p_min = ε_m p_at. The elastic step asks it for the trial's sqrt(p); the returns ask it after
// they have moved σ. A different low-stress treatment is a change of this struct alone.

#include <cmath>

#include "core/sym3.hpp"

namespace liquefy::material {

struct LowStressCutoff {
  double p_min;  ///< ε_m p_at [Pa]

  /// sqrt(p) of an elastic trial whose exact sqrt(p) is `sqrt_p` (negative when the elastic path
  /// would cross p = 0): kept while the trial stays at or above p_min, else sqrt(p_min), so a
  /// negative trial p never reaches sqrt. Sets `cut` when it applies.
  double trial_root(double sqrt_p, bool& cut) const {
    if (sqrt_p * std::abs(sqrt_p) < p_min) {
      cut = true;
      return std::sqrt(p_min);
    }
    return sqrt_p;
  }

  /// After a return: p < p_min ⇒ σ := (p_min / p) σ, which keeps the stress ratio r = s / p.
  /// True when it applied.
  bool limit(Sym3& stress, double p) const {
    if (!(p < p_min)) return false;
    stress *= p_min / p;
    return true;
  }
};

}  // namespace liquefy::material
