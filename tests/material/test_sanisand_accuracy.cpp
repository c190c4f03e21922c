// Integration accuracy (docs/material.md, "Verification" and "Accuracy"): iso-error maps of one
// strain increment and convergence of a drained triaxial curve in the sub-stepping tolerance ε_s.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "material/sanisand_table.hpp"
#include "triaxial_driver.hpp"

using namespace liquefy;
using namespace liquefy::material;
using namespace liquefy::material::testing;

namespace {
constexpr double kNoSubstepping = std::numeric_limits<double>::infinity();

/// The cutting plane at the source's ε_s 1e-3, with the sub-stepping floor 0.03 p_at: the guards of
/// the source's first-order return.
constexpr IntegrationOptions kCuttingPlane{.substep_tolerance = 1e-3,
                                           .substep_floor_ratio = 0.03,
                                           .rotation_tolerance = kNoSubstepping,
                                           .kernel = PlasticKernel::cutting_plane};

/// The cutting plane at another ε_s (floor 0.03 p_at).
IntegrationOptions cutting_plane(double substep_tolerance) {
  IntegrationOptions options = kCuttingPlane;
  options.substep_tolerance = substep_tolerance;
  return options;
}

/// The midpoint kernel at ε_s 3e-3, floor 0.01 p_at, no rotation bound.
constexpr IntegrationOptions kMidpoint3e3{.substep_tolerance = 3e-3,
                                          .substep_floor_ratio = 0.01,
                                          .rotation_tolerance = kNoSubstepping,
                                          .kernel = PlasticKernel::midpoint};

/// The default, spelled out: the guards below check these values, not `{}`.
constexpr IntegrationOptions kDefault{.substep_tolerance = 2e-2,
                                      .substep_floor_ratio = 0.01,
                                      .rotation_tolerance = 0.3,
                                      .kernel = PlasticKernel::relaxed_midpoint};

/// The midpoint kernel at the rule its explicit n needs (ε_s 1e-2, θ 0.04, floor 0.01 p_at).
constexpr IntegrationOptions kMidpoint{.substep_tolerance = 1e-2,
                                       .substep_floor_ratio = 0.01,
                                       .rotation_tolerance = 0.04,
                                       .kernel = PlasticKernel::midpoint};

/// The accuracy bar of a cyclic path (tolerance of the integration): before the strain criterion
/// the largest difference of p and q (or τ) from the accurate reference (the cutting plane at
/// ε_s 1e-4), over p0.
constexpr double kPathTolerance = 1e-4;

/// Stress after one axisymmetric increment (Δε_a axial, Δε_r radial) from `start`.
Sym3 one_increment(const SanisandParams& params, const SanisandState& start, double d_axial,
                   double d_radial, double substep_tolerance) {
  const Sym3 d_eps = tensor::from_components(d_radial, d_radial, d_axial, 0, 0, 0);
  const auto result = update(params, start, d_eps, cutting_plane(substep_tolerance));
  EXPECT_NE(result.info.status, Status::failed);
  return result.state.stress;
}

/// The source's reference: the same increment in sub-increments of at most 1e-7.
Sym3 reference_increment(const SanisandParams& params, const SanisandState& start, double d_axial,
                         double d_radial) {
  const int pieces =
      static_cast<int>(std::ceil(std::max(std::abs(d_axial), std::abs(d_radial)) / 1e-7));
  const Sym3 d_eps = tensor::from_components(d_radial, d_radial, d_axial, 0, 0, 0) / pieces;
  SanisandState state = start;
  for (int i = 0; i < pieces; ++i) {
    state = update(params, state, d_eps,
                   {.substep_tolerance = kNoSubstepping,
                    .yield_tolerance = 1e-12,
                    .kernel = PlasticKernel::cutting_plane})
                .state;
  }
  return state.stress;
}

double relative_error(const Sym3& sigma, const Sym3& reference) {
  return tensor::norm(sigma - reference) / tensor::norm(reference);
}

struct GridErrors {
  double worst_small = 0.0;                                  ///< |Δε| ≤ 1e-4
  double worst_large = 0.0;                                  ///< |Δε| = 1e-3
  double worst_large_axial = 0.0, worst_large_radial = 0.0;  ///< where worst_large is
  bool worst_large_unreliable = false;
  long substeps = 0;
};

/// The iso-error test's coarse grid under `options`, against the 1e-7 reference.
GridErrors grid_errors(const SanisandParams& params, const SanisandState& start,
                       const IntegrationOptions& options) {
  const double grid[] = {-1e-3, -1e-4, -5e-5, 0.0, 5e-5, 1e-4, 1e-3};
  GridErrors errors;
  for (double d_axial : grid) {
    for (double d_radial : grid) {
      if (d_axial == 0.0 && d_radial == 0.0) continue;
      const Sym3 d_eps = tensor::from_components(d_radial, d_radial, d_axial, 0, 0, 0);
      const auto result = update(params, start, d_eps, options);
      EXPECT_NE(result.info.status, Status::failed) << d_axial << ", " << d_radial;
      errors.substeps += result.info.substeps;
      const double delta = relative_error(result.state.stress,
                                          reference_increment(params, start, d_axial, d_radial));
      const bool small = std::max(std::abs(d_axial), std::abs(d_radial)) <= 1e-4;
      if (small) {
        errors.worst_small = std::max(errors.worst_small, delta);
      } else if (delta > errors.worst_large) {
        errors.worst_large = delta;
        errors.worst_large_axial = d_axial;
        errors.worst_large_radial = d_radial;
        errors.worst_large_unreliable = result.info.status == Status::unreliable;
      }
    }
  }
  return errors;
}
}  // namespace

// Ottawa F-65, p0 = 100 kPa, e0 = 0.555 (the iso-error map, docs/material.md (M34)), on a coarse
// grid.
TEST(SanisandAccuracy, IsoErrorMapWithinOnePercentUpTo1e4) {
  const SanisandParams params = sanisand_from_table("ottawa-f65", {}, {.sf = false});
  const SanisandState start = sanisand_initial_state(params, isotropic(100e3), 0.555);
  const double grid[] = {-1e-3, -1e-4, -5e-5, 0.0, 5e-5, 1e-4, 1e-3};
  double worst_small = 0.0, worst_large_substepped = 0.0, worst_large_plain = 0.0;
  for (double d_axial : grid) {
    for (double d_radial : grid) {
      if (d_axial == 0.0 && d_radial == 0.0) continue;
      const Sym3 reference = reference_increment(params, start, d_axial, d_radial);
      const double substepped =
          relative_error(one_increment(params, start, d_axial, d_radial, 1e-3), reference);
      const double plain = relative_error(
          one_increment(params, start, d_axial, d_radial, kNoSubstepping), reference);
      const bool small = std::max(std::abs(d_axial), std::abs(d_radial)) <= 1e-4;
      if (small) {
        worst_small = std::max(worst_small, substepped);
      } else {
        worst_large_substepped = std::max(worst_large_substepped, substepped);
        worst_large_plain = std::max(worst_large_plain, plain);
      }
    }
  }
  std::printf(
      "iso-error: worst delta (eps_s=1e-3, |de|<=1e-4) = %.2e; |de| = 1e-3: "
      "eps_s=1e-3 %.2e, no sub-stepping %.2e\n",
      worst_small, worst_large_substepped, worst_large_plain);
  EXPECT_LT(worst_small, 0.01);
  EXPECT_LT(worst_large_substepped, 0.01);
  EXPECT_GT(worst_large_plain, 2.0 * worst_large_substepped) << "sub-stepping must pay off";
}

// The error-controlled option on the same grid: at its default tolerance at least as accurate
// as the pressure rule for |Δε| ≤ 1e-4 and δ < 1 % up to 1e-3 (the source's bar), and its error
// falls with the tolerance.
TEST(SanisandAccuracy, IsoErrorMapErrorControlled) {
  const SanisandParams params = sanisand_from_table("ottawa-f65", {}, {.sf = false});
  const SanisandState start = sanisand_initial_state(params, isotropic(100e3), 0.555);
  const GridErrors rule = grid_errors(params, start, kCuttingPlane);
  IntegrationOptions controlled = kCuttingPlane;
  controlled.substepping = SubsteppingRule::error_controlled;
  const GridErrors fine = grid_errors(params, start, controlled);
  IntegrationOptions loose = controlled;
  loose.error_tolerance = 1e-2;
  const GridErrors coarse = grid_errors(params, start, loose);
  std::printf(
      "iso-error worst delta |de|<=1e-4 / =1e-3 (sub-steps over the grid): pressure rule "
      "%.2e / %.2e (%ld); error-controlled tol %.0e %.2e / %.2e (%ld), tol 1e-2 %.2e / %.2e "
      "(%ld)\n",
      rule.worst_small, rule.worst_large, rule.substeps, controlled.error_tolerance,
      fine.worst_small, fine.worst_large, fine.substeps, coarse.worst_small, coarse.worst_large,
      coarse.substeps);
  EXPECT_LT(fine.worst_small, 0.01);
  EXPECT_LT(fine.worst_large, 0.01);
  EXPECT_LE(fine.worst_small, rule.worst_small);
  // Not compared with the rule at 1e-3: the worst point there is (0, −1e-3), where p reaches
  // the low-stress cut-off and both results are `unreliable` (5e-3 vs 1.2e-3).
  EXPECT_LT(fine.worst_large, coarse.worst_large) << "the tolerance must control the error";
}

// Spec: drained triaxial, Ottawa F-65, p0 = 200 kPa, e0 = 0.555, increments 1e-4 to 10 %,
// ε_s = 1e-1, 1e-2, 1e-3: the curves converge.
TEST(SanisandAccuracy, DrainedCurveConvergesInSubstepTolerance) {
  const MaterialModel model = sanisand_from_table("ottawa-f65", {}, {.sf = false});
  auto curve = [&](double tolerance) {
    std::vector<double> q;
    TriaxialStep step{initial_state(model, isotropic(200e3), 0.555), {}, 0, 0};
    for (int i = 0; i < 1000; ++i) {
      step = drained_step(model, step, 1e-4, 200e3, cutting_plane(tolerance));
      EXPECT_NE(step.info.status, Status::failed);
      q.push_back(q_of(step.state));
    }
    return q;
  };
  const std::vector<double> reference = curve(1e-4);
  double q_max = 0.0;
  for (double q : reference) q_max = std::max(q_max, q);
  auto error = [&](double tolerance) {
    const std::vector<double> q = curve(tolerance);
    double worst = 0.0;
    for (std::size_t i = 0; i < q.size(); ++i)
      worst = std::max(worst, std::abs(q[i] - reference[i]));
    return worst / q_max;
  };
  const double e1 = error(1e-1), e2 = error(1e-2), e3 = error(1e-3);
  std::printf("drained curve error vs eps_s=1e-4: 1e-1 %.2e, 1e-2 %.2e, 1e-3 %.2e\n", e1, e2, e3);
  EXPECT_LT(e2, e1);
  EXPECT_LT(e3, e2);
  EXPECT_LT(e3, 0.005);
}

namespace {
struct DssRun {
  long increments_to_3_percent = -1;
  std::vector<double> p, tau;  ///< every 50 increments
  long floor_applied = 0;
  long substeps = 0;
};

/// Undrained cyclic DSS of the benchmark (Ottawa F-65 Sf, σ'v0 102 kPa, CSR 0.174, 1e-5
/// increments, reversal at the stress amplitude) until |γ| = 3 %.
DssRun cyclic_dss_to_3_percent(const IntegrationOptions& options) {
  const SanisandParams params = sanisand_from_table("ottawa-f65", {}, {.sf = true});
  SanisandState state =
      sanisand_initial_state(params, tensor::from_components(51e3, 51e3, 102e3, 0, 0, 0), 0.5836);
  DssRun run;
  double direction = 1.0, gamma = 0.0;
  for (long i = 0; i < 20000 && std::abs(gamma) < 0.03; ++i) {
    const auto result = update(
        params, state, tensor::from_components(0, 0, 0, 0, 0, 0.5 * direction * 1e-5), options);
    EXPECT_NE(result.info.status, Status::failed);
    state = result.state;
    run.floor_applied += result.info.substep_floor_applied;
    run.substeps += result.info.substeps;
    gamma += direction * 1e-5;
    if (i % 50 == 0) {
      run.p.push_back(tensor::mean(state.stress));
      run.tau.push_back(state.stress(0, 2));
    }
    if (std::abs(gamma) >= 0.03) run.increments_to_3_percent = i;
    if (direction * state.stress(0, 2) >= 0.174 * 102e3) direction = -direction;
  }
  return run;
}
}  // namespace

// The pressure floor 0.03 p_at of the cutting plane's sub-stepping rule against the source's plain
// rule on the Sf cyclic DSS that drives p to a few kPa: same increment at |γ| = 3 %, stress
// path within 1e-4 p0 (the plain rule's own error against ε_s = 1e-4 is 5e-3 p0 here), and
// fewer sub-increments. Documented study: docs/material.md, "Sub-stepping near the apex".
TEST(SanisandAccuracy, SubstepFloorMatchesPlainRuleOnCyclicDss) {
  const DssRun floored = cyclic_dss_to_3_percent(kCuttingPlane);
  IntegrationOptions plain_rule = kCuttingPlane;
  plain_rule.substep_floor_ratio = 0.0;
  const DssRun plain = cyclic_dss_to_3_percent(plain_rule);
  ASSERT_GT(plain.increments_to_3_percent, 0);
  EXPECT_EQ(floored.increments_to_3_percent, plain.increments_to_3_percent);
  double worst = 0.0;
  for (std::size_t i = 0; i < std::min(floored.p.size(), plain.p.size()); ++i) {
    worst = std::max(
        {worst, std::abs(floored.p[i] - plain.p[i]), std::abs(floored.tau[i] - plain.tau[i])});
  }
  std::printf(
      "DSS Sf to |gamma| 3 %%: %ld increments; path difference %.2e p0; sub-steps %ld "
      "(floor) vs %ld (plain); floor applied in %ld increments\n",
      plain.increments_to_3_percent, worst / 102e3, floored.substeps, plain.substeps,
      floored.floor_applied);
  EXPECT_LT(worst, 1e-4 * 102e3);
  EXPECT_GT(floored.floor_applied, 0);
  EXPECT_EQ(plain.floor_applied, 0);
  EXPECT_LT(floored.substeps, plain.substeps);
}

// The default against the accurate reference (the cutting plane at ε_s 1e-4 without a floor) on
// the Sf cyclic DSS to |γ| = 3 %: the same increment at the criterion, the path within the bar.
TEST(SanisandAccuracy, DefaultMatchesAccurateReferenceOnCyclicDss) {
  IntegrationOptions accurate = cutting_plane(1e-4);
  accurate.substep_floor_ratio = 0.0;
  const DssRun reference = cyclic_dss_to_3_percent(accurate);
  const DssRun chosen = cyclic_dss_to_3_percent(kDefault);
  ASSERT_GT(reference.increments_to_3_percent, 0);
  double worst = 0.0;
  for (std::size_t i = 0; i < std::min(chosen.p.size(), reference.p.size()); ++i) {
    worst = std::max({worst, std::abs(chosen.p[i] - reference.p[i]),
                      std::abs(chosen.tau[i] - reference.tau[i])});
  }
  const double chosen_error = worst / 102e3;
  std::printf(
      "DSS Sf to |gamma| 3 %% vs cutting plane eps_s 1e-4: increments %ld (reference %ld); path "
      "%.2e p0; sub-steps %ld\n",
      chosen.increments_to_3_percent, reference.increments_to_3_percent, chosen_error,
      chosen.substeps);
  EXPECT_EQ(chosen.increments_to_3_percent, reference.increments_to_3_percent);
  EXPECT_LT(chosen_error, kPathTolerance);
}

namespace {
struct TriaxialRun {
  long increments_to_marker = -1;  ///< first increment at |ε_a| = 2.5 %
  std::vector<double> p, q;        ///< every 50 increments
  long substeps = 0;
  long increments = 0;
};

/// The undrained cyclic triaxial of the benchmark (Toyoura DM04, p0 293 kPa, e0 0.808, reversal
/// at |q| = 114.2 kPa, 1e-5 axial increments) until |ε_a| = 2.5 %.
TriaxialRun cyclic_triaxial_to_marker(const IntegrationOptions& options) {
  const SanisandParams params = sanisand_from_table("toyoura-dm04", {}, {.sf = false});
  SanisandState state = sanisand_initial_state(params, isotropic(293e3), 0.808);
  TriaxialRun run;
  double direction = 1.0, axial = 0.0;
  for (long i = 0; i < 20000 && std::abs(axial) < 0.025; ++i) {
    const auto result =
        update(params, state, direction * tensor::from_components(-0.5e-5, -0.5e-5, 1e-5, 0, 0, 0),
               options);
    EXPECT_EQ(result.info.status, Status::ok);
    state = result.state;
    run.substeps += result.info.substeps;
    ++run.increments;
    axial += direction * 1e-5;
    const double q = state.stress(2, 2) - state.stress(0, 0);
    if (i % 50 == 0) {
      run.p.push_back(tensor::mean(state.stress));
      run.q.push_back(q);
    }
    if (std::abs(axial) >= 0.025) run.increments_to_marker = i;
    if (direction * q >= 114.2e3) direction = -direction;
  }
  return run;
}
}  // namespace

// The default against the accurate reference on the DM04 cyclic triaxial to |ε_a| = 2.5 %: the
// same increment at the criterion and the path within the bar, at fewer than 3 sub-increments per
// 1e-5 increment (its trial moves along n, so θ does not bind, and the midpoint kernel takes the
// elastic moduli at the midpoint).
TEST(SanisandAccuracy, DefaultMatchesAccurateReferenceOnCyclicTriaxial) {
  IntegrationOptions accurate = cutting_plane(1e-4);
  accurate.substep_floor_ratio = 0.0;
  const TriaxialRun reference = cyclic_triaxial_to_marker(accurate);
  const TriaxialRun chosen = cyclic_triaxial_to_marker(kDefault);
  ASSERT_GT(reference.increments_to_marker, 0);
  double worst = 0.0;
  for (std::size_t i = 0; i < std::min(chosen.p.size(), reference.p.size()); ++i)
    worst = std::max(
        {worst, std::abs(chosen.p[i] - reference.p[i]), std::abs(chosen.q[i] - reference.q[i])});
  const double chosen_error = worst / 293e3;
  const double substeps_per_increment =
      static_cast<double>(chosen.substeps) / static_cast<double>(chosen.increments);
  std::printf(
      "cyclic triaxial DM04 to |eps_a| 2.5 %% vs cutting plane eps_s 1e-4: increment %ld "
      "(reference %ld); path %.2e p0; %.2f sub-steps per increment\n",
      chosen.increments_to_marker, reference.increments_to_marker, chosen_error,
      substeps_per_increment);
  EXPECT_EQ(chosen.increments_to_marker, reference.increments_to_marker);
  EXPECT_LT(chosen_error, kPathTolerance);
  EXPECT_LT(substeps_per_increment, 3.0);
}

// The library's default is the combination the guards in this file check.
TEST(SanisandAccuracy, DefaultIsTheRelaxedMidpointKernel) {
  const IntegrationOptions defaults{};
  EXPECT_EQ(defaults.kernel, kDefault.kernel);
  EXPECT_EQ(defaults.substep_tolerance, kDefault.substep_tolerance);
  EXPECT_EQ(defaults.substep_floor_ratio, kDefault.substep_floor_ratio);
  EXPECT_EQ(defaults.rotation_tolerance, kDefault.rotation_tolerance);
  EXPECT_EQ(defaults.substepping, SubsteppingRule::pressure_rule);
}

// The midpoint kernel on the iso-error grid: the source's bar δ < 1 % for |Δε| ≤ 1e-4 with the
// default and at ε_s 3e-3, and up to 1e-3 at ε_s 1e-3, where it is at least as accurate as the
// cutting plane at the same ε_s for |Δε| ≤ 1e-4. (At ε_s 3e-3 and |Δε| = 1e-3 the worst point is
// (1e-4, −1e-3), where p reaches the low-stress cut-off and the status is `unreliable`.)
TEST(SanisandAccuracy, IsoErrorMapMidpointKernel) {
  const SanisandParams params = sanisand_from_table("ottawa-f65", {}, {.sf = false});
  const SanisandState start = sanisand_initial_state(params, isotropic(100e3), 0.555);
  const GridErrors rule = grid_errors(params, start, kCuttingPlane);
  IntegrationOptions midpoint_1e3 = kMidpoint3e3;
  midpoint_1e3.substep_tolerance = 1e-3;
  const GridErrors same_rule = grid_errors(params, start, midpoint_1e3);
  const GridErrors loose = grid_errors(params, start, kMidpoint3e3);
  const GridErrors chosen = grid_errors(params, start, kDefault);
  std::printf(
      "iso-error worst delta |de|<=1e-4 / =1e-3 (sub-steps over the grid): cutting plane "
      "%.2e / %.2e (%ld); midpoint eps_s 1e-3 %.2e / %.2e (%ld), 3e-3 %.2e / %.2e (%ld) at "
      "(%g, %g)%s\n",
      rule.worst_small, rule.worst_large, rule.substeps, same_rule.worst_small,
      same_rule.worst_large, same_rule.substeps, loose.worst_small, loose.worst_large,
      loose.substeps, loose.worst_large_axial, loose.worst_large_radial,
      loose.worst_large_unreliable ? " unreliable" : "");
  std::printf("iso-error worst delta, the default: %.2e / %.2e (%ld) at (%g, %g)%s\n",
              chosen.worst_small, chosen.worst_large, chosen.substeps, chosen.worst_large_axial,
              chosen.worst_large_radial, chosen.worst_large_unreliable ? " unreliable" : "");
  EXPECT_LT(chosen.worst_small, 0.01);
  EXPECT_LT(loose.worst_small, 0.01);
  EXPECT_LT(same_rule.worst_large, 0.01);
  EXPECT_LE(same_rule.worst_small, rule.worst_small);
}

namespace {
/// A state on the yield surface of the Ottawa reference model after 2000 1e-5 shear
/// increments (γ_xz) from the K0 state of the DSS workload: loading in simple shear, where the
/// trial stress leaves the narrow cone sideways and n at the trial is rotated.
SanisandState sheared_state(const SanisandParams& params) {
  SanisandState state =
      sanisand_initial_state(params, tensor::from_components(51e3, 51e3, 102e3, 0, 0, 0), 0.5836);
  for (int i = 0; i < 2000; ++i)
    state =
        update(params, state, tensor::from_components(0, 0, 0, 0, 0, 0.5e-5), kCuttingPlane).state;
  return state;
}

/// Relative stress error of `coarse` against `steps` equal cutting-plane steps of `d` from
/// `start` (ε_f 1e-12, no sub-stepping): the accurate end of the same increment.
double error_against_fine_steps(const SanisandParams& params, const SanisandState& start,
                                const Sym3& d, int steps, const SanisandState& coarse) {
  SanisandState fine = start;
  const IntegrationOptions reference{.substep_tolerance = kNoSubstepping,
                                     .yield_tolerance = 1e-12,
                                     .kernel = PlasticKernel::cutting_plane};
  for (int i = 0; i < steps; ++i)
    fine = update(params, fine, d / static_cast<double>(steps), reference).state;
  return tensor::norm(coarse.stress - fine.stress) / tensor::mean(fine.stress);
}

/// Stress error of one kernel step over a shear sub-increment `d_gamma` against 4096 steps.
double shear_step_error(const SanisandParams& params, const SanisandState& start, double d_gamma,
                        PlasticKernel kernel) {
  const Sym3 d = tensor::from_components(0, 0, 0, 0, 0, 0.5 * d_gamma);
  const IntegrationOptions one{.substep_tolerance = kNoSubstepping, .kernel = kernel};
  const auto coarse = update(params, start, d, one);
  EXPECT_TRUE(coarse.info.plastic);
  return error_against_fine_steps(params, start, d, 4096, coarse.state);
}
}  // namespace

// Why the kernel exists (docs/material.md, "Local error of a sub-increment"): in simple shear
// the cutting plane's local error is first order in the rotation of n (≈ h²), the midpoint's
// one order higher. Halving the sub-increment divides the former by ≈ 4 and the latter by more,
// and at the sub-increment size of the cutting plane's ε_s 1e-3 the midpoint error is far smaller.
TEST(SanisandAccuracy, MidpointKernelLocalErrorIsOneOrderHigherInShear) {
  const SanisandParams params = sanisand_from_table("ottawa-f65", {}, {.sf = false});
  const SanisandState state = sheared_state(params);
  const double h = 4e-6;  // γ step whose trial |Δσ| is ≈ 3e-3 p here
  const double cp = shear_step_error(params, state, h, PlasticKernel::cutting_plane);
  const double cp_half = shear_step_error(params, state, 0.5 * h, PlasticKernel::cutting_plane);
  const double mid = shear_step_error(params, state, h, PlasticKernel::midpoint);
  const double mid_half = shear_step_error(params, state, 0.5 * h, PlasticKernel::midpoint);
  std::printf(
      "shear sub-increment local error / p: cutting plane %.2e (h), %.2e (h/2); midpoint %.2e, "
      "%.2e\n",
      cp, cp_half, mid, mid_half);
  EXPECT_GT(cp / cp_half, 3.0);
  EXPECT_GT(mid / mid_half, 6.0);
  EXPECT_LT(mid, 0.1 * cp);
}

// Why the relaxed-direction kernel exists (docs/material.md, "Relaxed-direction midpoint
// kernel"): on the narrow cone a shear sub-increment whose trial crosses n by a good fraction
// of a cone radius rotates n within the sub-increment, which the midpoint kernel's explicit n
// follows only to second order in that rotation. The relaxed kernel integrates the rotation in
// closed form: one sub-increment of 1e-5 is tens of times more accurate than the midpoint's,
// and it stays second order (halving divides its error by ≈ 6).
TEST(SanisandAccuracy, RelaxedKernelLocalErrorInShear) {
  const SanisandParams params = sanisand_from_table("ottawa-f65", {}, {.sf = false});
  const SanisandState state = sheared_state(params);
  const double h = 1e-5;  // one increment of the DSS workload, as one sub-increment
  const double relaxed = shear_step_error(params, state, h, PlasticKernel::relaxed_midpoint);
  const double relaxed_half =
      shear_step_error(params, state, 0.5 * h, PlasticKernel::relaxed_midpoint);
  const double relaxed_quarter =
      shear_step_error(params, state, 0.25 * h, PlasticKernel::relaxed_midpoint);
  const double mid = shear_step_error(params, state, h, PlasticKernel::midpoint);
  const double mid_half = shear_step_error(params, state, 0.5 * h, PlasticKernel::midpoint);
  std::printf(
      "shear sub-increment 1e-5 local error / p: relaxed %.2e (h), %.2e (h/2), %.2e (h/4); "
      "midpoint %.2e, %.2e\n",
      relaxed, relaxed_half, relaxed_quarter, mid, mid_half);
  EXPECT_LT(relaxed, 0.25 * mid);
  EXPECT_LT(relaxed_half, 0.25 * mid_half);
  EXPECT_GT(relaxed / relaxed_half, 5.0);
  EXPECT_GT(relaxed_half / relaxed_quarter, 5.0);
}

// Where the trial does not cross n (axisymmetric triaxial: n, the trial's move and α stay on
// the axis) the relaxed kernel is the midpoint kernel: the sub-increments on the cone are handed
// to it (IntegrationOptions::relaxed_min_rotation), and with the hand-over off its closed-form
// direction is the axis too. Only the first increment, from the isotropic state inside the cone,
// takes the relaxed path either way (the trial meets the cone there): agreement to round-off.
TEST(SanisandAccuracy, RelaxedKernelIsTheMidpointKernelWithoutRotation) {
  const SanisandParams params = sanisand_from_table("toyoura-dm04", {}, {.sf = false});
  IntegrationOptions midpoint = kDefault;
  midpoint.kernel = PlasticKernel::midpoint;
  IntegrationOptions everywhere = kDefault;
  everywhere.relaxed_min_rotation = 0.0;
  SanisandState relaxed_state = sanisand_initial_state(params, isotropic(293e3), 0.808);
  SanisandState midpoint_state = relaxed_state, everywhere_state = relaxed_state;
  double worst = 0.0, worst_everywhere = 0.0;
  for (int i = 0; i < 3000; ++i) {
    const Sym3 d = tensor::from_components(-0.5e-5, -0.5e-5, 1e-5, 0, 0, 0);
    relaxed_state = update(params, relaxed_state, d, kDefault).state;
    midpoint_state = update(params, midpoint_state, d, midpoint).state;
    everywhere_state = update(params, everywhere_state, d, everywhere).state;
    const double p = tensor::mean(midpoint_state.stress);
    worst = std::max(worst, tensor::norm(relaxed_state.stress - midpoint_state.stress) / p);
    worst_everywhere = std::max(worst_everywhere,
                                tensor::norm(everywhere_state.stress - midpoint_state.stress) / p);
  }
  std::printf(
      "undrained triaxial against the midpoint kernel: relaxed %.2e p, relaxed direction "
      "everywhere %.2e p\n",
      worst, worst_everywhere);
  EXPECT_LT(worst, 1e-10);
  EXPECT_LT(worst_everywhere, 1e-9);
}

namespace {
/// The reference cyclic DSS of the benchmark (Ottawa F-65, CSR 0.174): its parameters and start.
struct DssSample {
  SanisandParams params = sanisand_from_table("ottawa-f65", {}, {.sf = false});
  SanisandState start =
      sanisand_initial_state(params, tensor::from_components(51e3, 51e3, 102e3, 0, 0, 0), 0.5836);
};

/// p and τ of `state` appended to `path` every 50 increments.
void sample_dss(std::size_t increment, const SanisandState& state, std::vector<double>& path) {
  if (increment % 50 != 0) return;
  path.push_back(tensor::mean(state.stress));
  path.push_back(state.stress(0, 2));
}

/// The closed-loop DSS under `options`, first 6000 increments: its strain increments and p and
/// τ every 50.
struct ClosedLoopDss {
  std::vector<Sym3> increments;
  std::vector<double> path;
};
ClosedLoopDss closed_loop_dss(const IntegrationOptions& options) {
  const DssSample sample;
  SanisandState state = sample.start;
  ClosedLoopDss run;
  double direction = 1.0;
  for (std::size_t i = 0; i < 6000; ++i) {
    run.increments.push_back(tensor::from_components(0, 0, 0, 0, 0, 0.5 * direction * 1e-5));
    const auto result = update(sample.params, state, run.increments.back(), options);
    EXPECT_EQ(result.info.status, Status::ok);
    state = result.state;
    sample_dss(i, state, run.path);
    if (direction * state.stress(0, 2) >= 0.174 * 102e3) direction = -direction;
  }
  return run;
}

std::vector<double> dss_path(const IntegrationOptions& options) {
  return closed_loop_dss(options).path;
}

/// p and τ every 50 increments of `increments` replayed open-loop under `options`: the same
/// strain history for every option set, so no reversal can fall on another increment (the
/// closed-loop path's reversals include near-ties of ≈ 1 Pa, docs/material.md).
std::vector<double> dss_replay(const std::vector<Sym3>& increments,
                               const IntegrationOptions& options) {
  const DssSample sample;
  SanisandState state = sample.start;
  std::vector<double> path;
  for (std::size_t i = 0; i < increments.size(); ++i) {
    const auto result = update(sample.params, state, increments[i], options);
    EXPECT_EQ(result.info.status, Status::ok);
    state = result.state;
    sample_dss(i, state, path);
  }
  return path;
}

double largest_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double worst = 0.0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i)
    worst = std::max(worst, std::abs(a[i] - b[i]));
  return worst;
}
}  // namespace

// Same limit (an integrator, not a different model): at ε_s = 1e-4 the midpoint kernel gives the
// cutting plane's closed-loop cyclic DSS path to round-off-sized differences of its reversals,
// and at its rule (ε_s 1e-2, θ 0.04) it is within the bar of that path.
TEST(SanisandAccuracy, MidpointKernelConvergesToTheSameDssPath) {
  const std::vector<double> limit = dss_path(cutting_plane(1e-4));
  IntegrationOptions midpoint_1e4 = kMidpoint3e3;
  midpoint_1e4.substep_tolerance = 1e-4;
  const double same_limit = largest_difference(dss_path(midpoint_1e4), limit) / 102e3;
  const double midpoint_error = largest_difference(dss_path(kMidpoint), limit) / 102e3;
  std::printf(
      "DSS path vs cutting plane eps_s 1e-4 (/p0): midpoint eps_s 1e-4 %.2e, midpoint eps_s 1e-2 "
      "theta 0.04 %.2e\n",
      same_limit, midpoint_error);
  EXPECT_LT(same_limit, 0.1 * kPathTolerance);
  EXPECT_LT(midpoint_error, kPathTolerance);
}

// Same limit for the relaxed-direction kernel: at ε_s = 1e-4 (no rotation bound) it gives the
// cutting plane's closed-loop DSS path to round-off-sized differences, and at the default
// (≈ 2 sub-increments per increment) it is within the bar of the accurate path on the same strain
// history (open loop: the closed loop's reversals include near-ties of ≈ 1 Pa of τ, which would
// make a reversal one increment early or late a coin toss).
TEST(SanisandAccuracy, RelaxedKernelConvergesToTheSameDssPath) {
  const IntegrationOptions accurate = cutting_plane(1e-4);
  // The accurate run's own increments replayed under its own options are its path, bit for bit:
  // one run gives the closed-loop limit, the history and the open-loop reference.
  const ClosedLoopDss accurate_run = closed_loop_dss(accurate);
  const std::vector<double>& limit = accurate_run.path;
  IntegrationOptions relaxed_fine = kMidpoint3e3;
  relaxed_fine.substep_tolerance = 1e-4;
  relaxed_fine.kernel = PlasticKernel::relaxed_midpoint;
  const double same_limit = largest_difference(dss_path(relaxed_fine), limit) / 102e3;
  const double relaxed_error =
      largest_difference(dss_replay(accurate_run.increments, kDefault), limit) / 102e3;
  std::printf(
      "DSS path vs cutting plane eps_s 1e-4 (/p0): relaxed eps_s 1e-4 %.2e; open loop: relaxed "
      "eps_s 2e-2 theta 0.3 %.2e\n",
      same_limit, relaxed_error);
  EXPECT_LT(same_limit, 0.1 * kPathTolerance);
  EXPECT_LT(relaxed_error, kPathTolerance);
}

// The drained curve of DrainedCurveConvergesInSubstepTolerance under the midpoint kernel at
// ε_s = 3e-3 and under the default, against the cutting plane's ε_s = 1e-4 curve: within
// kDrainedTolerance of its largest q.
TEST(SanisandAccuracy, MidpointKernelDrainedCurve) {
  constexpr double kDrainedTolerance = 5e-5;
  const MaterialModel model = sanisand_from_table("ottawa-f65", {}, {.sf = false});
  auto curve = [&](const IntegrationOptions& options) {
    std::vector<double> q;
    TriaxialStep step{initial_state(model, isotropic(200e3), 0.555), {}, 0, 0};
    for (int i = 0; i < 1000; ++i) {
      step = drained_step(model, step, 1e-4, 200e3, options);
      EXPECT_NE(step.info.status, Status::failed);
      q.push_back(q_of(step.state));
    }
    return q;
  };
  const std::vector<double> reference = curve(cutting_plane(1e-4));
  const std::vector<double> midpoint = curve(kMidpoint3e3);
  const std::vector<double> chosen = curve(kDefault);
  double q_max = 0.0, midpoint_error = 0.0, chosen_error = 0.0;
  for (std::size_t i = 0; i < reference.size(); ++i) {
    q_max = std::max(q_max, reference[i]);
    midpoint_error = std::max(midpoint_error, std::abs(midpoint[i] - reference[i]));
    chosen_error = std::max(chosen_error, std::abs(chosen[i] - reference[i]));
  }
  std::printf("drained curve error vs eps_s=1e-4: midpoint 3e-3 %.2e, the default %.2e\n",
              midpoint_error / q_max, chosen_error / q_max);
  EXPECT_LT(midpoint_error, kDrainedTolerance * q_max);
  EXPECT_LT(chosen_error, kDrainedTolerance * q_max);
}
