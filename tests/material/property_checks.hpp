#pragma once
// Property checks shared by the default (10^4) and long (10^6) runs.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <ostream>
#include <random>

#include "material/sanisand.hpp"
#include "random_states.hpp"

namespace liquefy::material::testing {
inline constexpr double kNoRotationBound = std::numeric_limits<double>::infinity();

struct RobustnessTally {
  int ok = 0, unreliable = 0, failed = 0;
};
/// The tally of the cases that did not fail, for an assertion's message.
inline std::ostream& operator<<(std::ostream& out, const RobustnessTally& tally) {
  return out << "ok " << tally.ok << " unreliable " << tally.unreliable;
}

/// The coarse rule the robustness contract is checked under for every kernel: sub-increments of
/// a tenth of p's worth of trial stress, no rotation bound.
inline IntegrationOptions coarse_options(PlasticKernel kernel) {
  return {.substep_tolerance = 0.1, .rotation_tolerance = kNoRotationBound, .kernel = kernel};
}

/// Random states and increments up to `max_strain` per component: every result is finite,
/// satisfies f ≤ ε_f p and p ≥ p_min, has l no lower than the healing of its volume change
/// allows (l only grows otherwise) and no fabric beyond z_max — or is a failure that returned
/// the start state.
inline RobustnessTally check_robustness(const SanisandParams& params, int cases, double max_strain,
                                        unsigned seed, const IntegrationOptions& options = {}) {
  std::mt19937_64 rng(seed);
  RobustnessTally tally;
  const double p_min = options.low_stress_ratio * params.p_at;
  for (int i = 0; i < cases; ++i) {
    const SanisandState start = random_state(params, rng);
    const Sym3 d_eps = random_increment(rng, max_strain);
    const auto result = update(params, start, d_eps, options);
    if (result.info.status == Status::failed) {
      ++tally.failed;
      EXPECT_EQ(result.state, start) << "a failure must return the start state";
      continue;
    }
    result.info.status == Status::ok ? ++tally.ok : ++tally.unreliable;
    const SanisandState& end = result.state;
    const double p = tensor::mean(end.stress);
    EXPECT_TRUE(end.alpha.allFinite() && end.fabric.allFinite() && std::isfinite(end.void_ratio))
        << "case " << i;
    EXPECT_LE(yield_function(params, end.stress, end.alpha),
              options.yield_tolerance * p * (1 + 1e-12))
        << "case " << i;
    EXPECT_GE(p, p_min * (1 - 1e-12)) << "case " << i << ": below the low-stress cut-off";
    // dz = −c_z <−dε_v^p> (z_max n + z) pulls z towards −z_max n, never beyond.
    EXPECT_LE(tensor::norm(end.fabric),
              std::max(tensor::norm(start.fabric), params.z_max) * (1 + 1e-12))
        << "case " << i;
    const double healed =
        params.sf ? start.liquefaction_factor * std::exp(-params.c_r * std::abs(d_eps.trace()))
                  : start.liquefaction_factor;
    EXPECT_GE(end.liquefaction_factor, healed * (1 - 1e-12)) << "case " << i;
    if (!params.sf) {
      EXPECT_EQ(end.liquefaction_factor, start.liquefaction_factor) << "case " << i;
    }
    if (::testing::Test::HasFailure()) break;  // one dumped case is enough
  }
  return tally;
}

/// Objectivity: rotating the state and the increment rotates the result.
inline void check_objectivity(const SanisandParams& params, int cases, unsigned seed) {
  std::mt19937_64 rng(seed);
  for (int i = 0; i < cases; ++i) {
    const SanisandState start = random_state(params, rng);
    const Sym3 d_eps = random_increment(rng, 2e-4);
    const Sym3 Q = random_rotation(rng);
    auto rotate = [&](const Sym3& a) -> Sym3 { return tensor::symmetrize(Q * a * Q.transpose()); };
    SanisandState rotated = start;
    rotated.stress = rotate(start.stress);
    rotated.alpha = rotate(start.alpha);
    rotated.alpha_in = rotate(start.alpha_in);
    rotated.alpha_in_previous = rotate(start.alpha_in_previous);
    rotated.fabric = rotate(start.fabric);
    const auto plain = update(params, start, d_eps, {});
    const auto turned = update(params, rotated, rotate(d_eps), {});
    ASSERT_EQ(plain.info.status, turned.info.status) << "case " << i;
    const Sym3 expected = rotate(plain.state.stress);
    const double error = tensor::norm(turned.state.stress - expected) / tensor::norm(expected);
    ASSERT_LT(error, 1e-10) << "case " << i;
    const double alpha_error = tensor::norm(turned.state.alpha - rotate(plain.state.alpha));
    ASSERT_LT(alpha_error, 1e-10 * std::max(1.0, tensor::norm(plain.state.alpha))) << "case " << i;
  }
}

}  // namespace liquefy::material::testing
