// Overshooting correction, Sf extension, undrained behaviour, tangents, drift correction,
// bad input (docs/material.md (M1)–(M25)).

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "core/error.hpp"
#include "material/material.hpp"
#include "material/sanisand_table.hpp"
#include "random_states.hpp"
#include "triaxial_driver.hpp"

using namespace liquefy;
using namespace liquefy::material;
using namespace liquefy::material::testing;

namespace {
/// Worst relative excess of q over the monotonic curve while reloading, and the relative
/// difference 1 % of axial strain after the reversal, for an unload of `amplitude` at 0.5 %.
struct ReloadCheck {
  double max_excess, gap_after_one_percent;
};
ReloadCheck unload_reload(bool overshooting, double amplitude) {
  const MaterialModel model =
      sanisand_from_table("toyoura", {}, {.overshooting = overshooting, .sf = false});
  const double d = 1e-5;
  TriaxialStep monotonic{initial_state(model, isotropic(100e3), 0.833), {}, 0, 0};
  std::vector<double> q_monotonic;
  while (monotonic.axial_strain < 0.0151) {
    monotonic = drained_step(model, monotonic, d, 100e3);
    q_monotonic.push_back(q_of(monotonic.state));
  }
  TriaxialStep path{initial_state(model, isotropic(100e3), 0.833), {}, 0, 0};
  while (path.axial_strain < 0.005 - 1e-12) path = drained_step(model, path, d, 100e3);
  while (path.axial_strain > 0.005 - amplitude + 1e-12) path = drained_step(model, path, -d, 100e3);
  ReloadCheck check{-1.0, 0.0};
  while (path.axial_strain < 0.015 - 1e-12) {
    path = drained_step(model, path, d, 100e3);
    EXPECT_NE(path.info.status, Status::failed);
    if (path.axial_strain <= 0.005) continue;
    const auto k = static_cast<std::size_t>(std::lround(path.axial_strain / d)) - 1;
    const double relative = (q_of(path.state) - q_monotonic[k]) / q_monotonic[k];
    check.max_excess = std::max(check.max_excess, relative);
    check.gap_after_one_percent = relative;
  }
  return check;
}

SanisandState state_at(const SanisandParams& params, double p, double ratio, double e, double l) {
  // Triaxial compression state inside the cone, α just behind r, loading in compression.
  const Sym3 r = ratio * tensor::from_components(-1, -1, 2, 0, 0, 0) / 3.0;
  SanisandState s = sanisand_initial_state(params, p * (Sym3::Identity() + r), e);
  s.alpha = r - 0.9 * std::sqrt(2.0 / 3.0) * params.m * r / tensor::norm(r);
  s.alpha_in = Sym3::Zero();
  s.liquefaction_factor = l;
  return s;
}
}  // namespace

// Spec case: Toyoura, p0 = 100 kPa, e0 = 0.833; unloads of 2e-4 and 3e-4 axial strain at
// 0.5 % give e_eq^p < ē_eq^p = 1e-4 while unloading.
TEST(SanisandOvershooting, ReloadRejoinsMonotonicCurveWithCorrection) {
  for (double amplitude : {2e-4, 3e-4}) {
    const ReloadCheck corrected = unload_reload(true, amplitude);
    EXPECT_LT(corrected.max_excess, 0.005) << "amplitude " << amplitude;
    EXPECT_LT(std::abs(corrected.gap_after_one_percent), 0.01) << "amplitude " << amplitude;
    const ReloadCheck plain = unload_reload(false, amplitude);
    EXPECT_GT(plain.max_excess, 0.1) << "amplitude " << amplitude << ": DM04 overshoots";
  }
}

TEST(SanisandUndrained, DenseSampleDilatesAfterPhaseTransformation) {
  const MaterialModel model = sanisand_from_table("ottawa-f65", {}, {.sf = false});
  TriaxialStep step{initial_state(model, isotropic(100e3), 0.555), {}, 0, 0};
  double p_min = 100e3, q_at_p_min = 0.0;
  for (int i = 0; i < 500; ++i) {  // 5 % axial strain
    step = undrained_step(model, step, 1e-4);
    ASSERT_NE(step.info.status, Status::failed);
    if (p_of(step.state) < p_min) {
      p_min = p_of(step.state);
      q_at_p_min = q_of(step.state);
    }
  }
  EXPECT_LT(p_min, 0.95 * 100e3) << "contractive before phase transformation";
  EXPECT_GT(p_of(step.state), 2.0 * p_min) << "dilative after phase transformation";
  EXPECT_GT(q_of(step.state), 2.0 * q_at_p_min);
}

TEST(SanisandUndrained, LooseSampleLosesStrength) {
  const MaterialModel model = sanisand_from_table("toyoura-dm04");
  TriaxialStep step{initial_state(model, isotropic(100e3), 0.95), {}, 0, 0};
  double q_peak = 0.0;
  for (int i = 0; i < 300; ++i) {
    step = undrained_step(model, step, 1e-4);
    ASSERT_NE(step.info.status, Status::failed);
    q_peak = std::max(q_peak, q_of(step.state));
  }
  EXPECT_LT(q_of(step.state), 0.8 * q_peak) << "static liquefaction of a loose sample";
  EXPECT_LT(p_of(step.state), 0.5 * 100e3);
}

TEST(SanisandSf, FactorLimits) {
  const SanisandParams params = sanisand_from_table("ottawa-f65");
  const double p_th = params.p_th;
  EXPECT_DOUBLE_EQ(sf_factor(params, 2.0 * p_th, 0.7), 1.0 + params.f_l);  // p_r ≥ 1
  EXPECT_DOUBLE_EQ(sf_factor(params, p_th, 1.0), 1.0 + params.f_l);
  EXPECT_DOUBLE_EQ(sf_factor(params, 0.3 * p_th, 0.0), 1.0 + params.f_l);  // l = 0
  EXPECT_DOUBLE_EQ(sf_factor(params, 0.5 * p_th, 1.0), std::pow(0.5, params.x) + params.f_l);
  EXPECT_NEAR(sf_factor(params, 1e-9 * p_th, 1.0), params.f_l, 1e-12);  // p → 0, l = 1
  double previous = sf_factor(params, 0.0 + 1e-12, 0.5);
  for (double p_r = 0.05; p_r <= 1.0; p_r += 0.05) {
    const double value = sf_factor(params, p_r * p_th, 0.5);
    EXPECT_GT(value, previous) << "φ grows with p_r";
    previous = value;
  }
  SanisandParams reference = params;
  reference.sf = false;
  EXPECT_EQ(sf_factor(reference, 0.1 * p_th, 1.0), 1.0) << "Sf off: exactly the reference model";
}

TEST(SanisandSf, PlasticVolumetricStrainRateUnchangedByFactor) {
  SanisandParams params = sanisand_from_table("ottawa-f65");
  const SanisandState state = state_at(params, 0.4 * params.p_th, 0.5, 0.6, 0.8);
  const SanisandPoint with = evaluate(params, state);
  SanisandParams reference = params;
  reference.sf = false;
  const SanisandPoint without = evaluate(reference, state);
  ASSERT_LT(with.flow.sf_factor, 0.5);
  EXPECT_NEAR(with.flow.D / without.flow.D, with.flow.sf_factor, 1e-12);
  EXPECT_NEAR(with.flow.K_p / without.flow.K_p, with.flow.sf_factor, 1e-12);
  const Sym3 d_sigma = tensor::from_components(-10, -10, 50, 5, 0, 0);
  const double cone = std::sqrt(2.0 / 3.0) * params.m;
  const double rate_with = loading_index_for_stress(with.flow, with.n, cone, d_sigma) * with.flow.D;
  const double rate_without =
      loading_index_for_stress(without.flow, without.n, cone, d_sigma) * without.flow.D;
  ASSERT_GT(rate_without, 0.0);
  EXPECT_NEAR(rate_with, rate_without, 1e-12 * std::abs(rate_without));
}

TEST(SanisandSf, LiquefactionFactorGrowsOnlyBelowThresholdWhilePlastic) {
  const SanisandParams params = sanisand_from_table("ottawa-f65");
  std::mt19937_64 rng(3);
  int grew = 0;
  for (int history = 0; history < 2000; ++history) {
    SanisandState state = random_state(params, rng);
    state.stress *= 0.02 * params.p_th / tensor::mean(state.stress) *
                    (1.0 + 100.0 * std::uniform_real_distribution<double>(0, 1)(rng));
    for (int step = 0; step < 10; ++step) {
      const auto result = update(params, state, random_increment(rng, 2e-5), {});
      ASSERT_NE(result.info.status, Status::failed);
      const double l0 = state.liquefaction_factor, l1 = result.state.liquefaction_factor;
      if (l1 > l0) {
        ++grew;
        EXPECT_TRUE(result.info.plastic);
        EXPECT_LT(std::min(tensor::mean(state.stress), tensor::mean(result.state.stress)),
                  params.p_th);
      }
      state = result.state;
    }
  }
  EXPECT_GT(grew, 1000) << "histories must actually exercise the growth of l";
}

// The exact integral of dl/dλ = k (1 − l)^n_l: its derivative is the rate law (central
// differences), and steps compose (growing by Δ1 then Δ2 is growing by Δ1 + Δ2), as an exact
// solution must and an explicit or clamped step would not. n_l = 1 and 0 are the closed forms'
// special cases; n_l < 1 reaches l = 1 in finite λ.
TEST(SanisandSf, LiquefactionGrowthIsTheExactIntegralOfItsRateLaw) {
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int i = 0; i < 2000; ++i) {
    const double n_l = i % 4 == 0 ? 1.0 : (i % 4 == 1 ? 0.5 : 8.0 * unit(rng) + 1.5);
    const double l0 = 0.9 * unit(rng);
    const double k = 10.0 + 500.0 * unit(rng);
    const double step = 1e-5 + 1e-3 * unit(rng);
    const double l1 = grow_liquefaction_factor(l0, k, n_l, step);
    ASSERT_GT(l1, l0) << "case " << i;
    if (l1 >= 1.0) continue;  // reached 1 within the step (n_l < 1)
    // h: truncation error (h k n_l)² / 6 ≤ 4e-6 relative; round-off 1e-16 / h
    const double h = 1e-3 * step;
    const double derivative = (grow_liquefaction_factor(l0, k, n_l, step + h) -
                               grow_liquefaction_factor(l0, k, n_l, step - h)) /
                              (2.0 * h);
    const double rate = k * std::pow(1.0 - l1, n_l);
    EXPECT_NEAR(derivative, rate, 1e-4 * rate + 1e-15 / h) << "case " << i << " n_l " << n_l;
    const double split = unit(rng) * step;
    const double composed =
        grow_liquefaction_factor(grow_liquefaction_factor(l0, k, n_l, split), k, n_l, step - split);
    EXPECT_NEAR(composed, l1, 1e-12) << "case " << i << " n_l " << n_l;
  }
  EXPECT_EQ(grow_liquefaction_factor(0.3, 100.0, 0.5, 1.0), 1.0) << "n_l < 1 reaches 1";
  EXPECT_EQ(grow_liquefaction_factor(0.3, -5.0, 8.0, 1e-3), 0.3) << "no growth without loading";
}

// The update grows l by its rate law: on a liquefied state loaded plastically in one small
// cutting-plane step, Δl = p_cyc c_l <1 − p_r> (1 − l)^n_l ΔL to first order, with ΔL from the
// growth of e_eq^p (Δe_eq^p = ΔL sqrt(2/3) |R'|, no reversal in between).
TEST(SanisandSf, UpdateGrowsLiquefactionFactorByItsRateLaw) {
  const SanisandParams params = sanisand_from_table("ottawa-f65", {{"a", 2.0}});
  const IntegrationOptions one_step{.substep_tolerance = std::numeric_limits<double>::infinity(),
                                    .yield_tolerance = 1e-12,
                                    .kernel = PlasticKernel::cutting_plane};
  for (double p_ratio : {0.2, 0.5, 0.9}) {
    SanisandState state = state_at(params, p_ratio * params.p_th, 0.5, 0.6, 0.3);
    state.p_in = 30e3;
    const Sym3 load = tensor::from_components(-0.5, -0.5, 1.0, 0, 0, 0);
    // onto the cone first, then one small plastic step
    for (int i = 0; i < 20; ++i) state = update(params, state, 1e-6 * load, one_step).state;
    ASSERT_GT(yield_function(params, state.stress, state.alpha),
              -1e-9 * tensor::mean(state.stress));
    const auto result = update(params, state, 1e-8 * load, one_step);
    ASSERT_TRUE(result.info.plastic);
    ASSERT_EQ(result.state.alpha_in, state.alpha_in) << "no reversal";
    const SanisandPoint point = evaluate(params, state);
    const Sym3 R_dev = deviatoric_flow(point.flow, point.n, point.flow.n2);
    const double d_lambda = (result.state.eq_plastic_strain - state.eq_plastic_strain) /
                            (std::sqrt(2.0 / 3.0) * tensor::norm(R_dev));
    ASSERT_GT(d_lambda, 0.0);
    const double p = tensor::mean(state.stress), l = state.liquefaction_factor;
    const double rate = std::pow(state.p_in / params.p_inr, params.a) * params.c_l *
                        (1.0 - p / params.p_th) * std::pow(1.0 - l, params.n_l);
    const double dl = result.state.liquefaction_factor - l;
    EXPECT_NEAR(dl, rate * d_lambda, 1e-3 * rate * d_lambda) << "p / p_th " << p_ratio;
  }
}

TEST(SanisandSf, LiquefactionFactorDecaysUnderDrainedVolumeChange) {
  const SanisandParams params = sanisand_from_table("toyoura", {{"c_r", 250.0}});
  SanisandState state = sanisand_initial_state(params, isotropic(50e3), 0.8);
  state.liquefaction_factor = 0.6;
  const double d_ev = 1e-4;  // isotropic: elastic, only the −c_r l |dεv| term acts
  const auto compressed = update(params, state, (d_ev / 3) * Sym3::Identity(), {});
  EXPECT_FALSE(compressed.info.plastic);
  EXPECT_NEAR(compressed.state.liquefaction_factor, 0.6 * std::exp(-250.0 * d_ev), 1e-12);
  const auto swelled = update(params, state, (-d_ev / 3) * Sym3::Identity(), {});
  EXPECT_NEAR(swelled.state.liquefaction_factor, 0.6 * std::exp(-250.0 * d_ev), 1e-12);
  const SanisandParams no_recovery = sanisand_from_table("toyoura");
  const auto kept = update(no_recovery, state, (d_ev / 3) * Sym3::Identity(), {});
  EXPECT_EQ(kept.state.liquefaction_factor, 0.6);
}

TEST(SanisandSf, OffIsExactlyTheReferenceModel) {
  // Sf constants must not matter at all when the extension is off.
  const SanisandParams a = sanisand_from_table("toyoura", {}, {.sf = false});
  const SanisandParams b = sanisand_from_table(
      "toyoura", {{"x", 9.0}, {"c_l", 400.0}, {"p_th_kpa", 40.0}}, {.sf = false});
  std::mt19937_64 rng(8);
  for (int i = 0; i < 200; ++i) {
    const SanisandState s = random_state(a, rng);
    const Sym3 d = random_increment(rng, 1e-4);
    EXPECT_EQ(update(a, s, d, {}).state, update(b, s, d, {}).state);
  }
}

TEST(SanisandTangent, ElastoplasticTangentMatchesFiniteDifferences) {
  const SanisandParams params = sanisand_from_table("toyoura-dm04");
  const SanisandState start = state_at(params, 100e3, 0.6, 0.8, 0.0);
  const IntegrationOptions one_step{.substep_tolerance = std::numeric_limits<double>::infinity(),
                                    .yield_tolerance = 1e-12,
                                    .tangent = TangentKind::elastoplastic};
  const Sym3 base = tensor::from_components(-2e-6, -2e-6, 1e-5, 0, 0, 0);  // plastic loading
  const auto loaded = update(params, start, base, one_step);
  ASSERT_TRUE(loaded.info.plastic);
  // Directional derivatives along continued loading, tilted towards each component.
  const Voigt6 loading = tensor::to_voigt_engineering_strain(base).normalized();
  const double h = 1e-9;
  for (int j = 0; j < 6; ++j) {
    Voigt6 direction = loading;
    direction(j) += 0.3;
    const auto plus = update(params, loaded.state,
                             tensor::from_voigt_engineering_strain(h * direction), one_step);
    ASSERT_TRUE(plus.info.plastic) << "component " << j;
    const Voigt6 numeric = (tensor::to_voigt_stress(plus.state.stress) -
                            tensor::to_voigt_stress(loaded.state.stress)) /
                           h;
    const Voigt6 analytic = loaded.tangent * direction;
    EXPECT_LT((numeric - analytic).norm(), 1e-3 * analytic.norm()) << "component " << j;
    const Voigt6 elastic = SanisandTraits::elastic_tangent(params, loaded.state) * direction;
    EXPECT_GT((numeric - elastic).norm(), 0.05 * analytic.norm()) << "plasticity must matter";
  }
}

// A state pushed outside its cone (as averaging sub-zone states does) returns to it: σ moves by
// the order of the push (the consistent correction takes σ back along C^e : R, not along the
// push, so by up to a few times its size), and only σ and α change.
TEST(SanisandDrift, CorrectsAveragedStateBackToYieldSurface) {
  const SanisandParams params = sanisand_from_table("ottawa-f65");
  std::mt19937_64 rng(21);
  int corrected_cases = 0;
  for (int i = 0; i < 500; ++i) {
    SanisandState s = random_state(params, rng);
    const double p = tensor::mean(s.stress);
    const Sym3 push = p * random_deviator(rng, 0.05);
    s.stress += push;  // pushed outside, as averaging does
    const double f0 = yield_function(params, s.stress, s.alpha);
    const auto corrected = drift_correct(params, s, {});
    ASSERT_NE(corrected.info.status, Status::failed) << "case " << i;
    if (f0 <= 0.0) {
      EXPECT_EQ(corrected.state, s) << "admissible states are left alone";
      continue;
    }
    ++corrected_cases;
    const SanisandState& c = corrected.state;
    EXPECT_LE(tensor::norm(c.stress - s.stress), 4.0 * tensor::norm(push)) << "case " << i;
    EXPECT_EQ(c.fabric, s.fabric);
    EXPECT_EQ(c.alpha_in, s.alpha_in);
    EXPECT_EQ(c.void_ratio, s.void_ratio);
    EXPECT_EQ(c.liquefaction_factor, s.liquefaction_factor);
    EXPECT_EQ(c.eq_plastic_strain, s.eq_plastic_strain);
  }
  EXPECT_GT(corrected_cases, 100) << "the cases must exercise the correction";
}

// The solvers' in-place paths (material::update_state, material::drift_correct_if_outside) are
// the copying ones bit for bit: same end state, same status and counters, the state left as it
// was where the update or the correction fails. Sf on, so l, the cut-off and the liquefied
// kernels take part; increments up to 1e-3 so that sub-stepping and plasticity do.
TEST(SanisandInPlace, UpdateAndDriftCorrectionEqualTheCopyingCallsBitwise) {
  SanisandParams params = sanisand_from_table("ottawa-f65");
  params.sf = true;
  const MaterialModel model = params;
  std::mt19937_64 rng(33);
  int plastic = 0, corrected = 0;
  for (int i = 0; i < 400; ++i) {
    const SanisandState start = random_state(params, rng);
    const Sym3 increment = random_increment(rng, i % 2 == 0 ? 1e-5 : 1e-3);
    const auto copied = update(params, start, increment, {});
    MaterialState in_place = start;
    const UpdateInfo info = update_state(model, in_place, increment, {});
    ASSERT_EQ(info.status, copied.info.status) << "case " << i;
    EXPECT_EQ(info.substeps, copied.info.substeps) << "case " << i;
    EXPECT_EQ(info.iterations, copied.info.iterations) << "case " << i;
    EXPECT_EQ(info.yield_ratio, copied.info.yield_ratio) << "case " << i;
    EXPECT_EQ(info.plastic, copied.info.plastic) << "case " << i;
    EXPECT_EQ(std::get<SanisandState>(in_place),
              copied.info.status == Status::failed ? start : copied.state)
        << "case " << i;
    plastic += copied.info.plastic ? 1 : 0;

    SanisandState pushed = start;
    pushed.stress += tensor::mean(start.stress) * random_deviator(rng, 0.05);
    const auto ratio = yield_function_ratio(params, pushed);
    MaterialState fused = pushed;
    const DriftOutcome outcome = drift_correct_if_outside(model, fused, {});
    if (!(ratio && *ratio > IntegrationOptions{}.yield_tolerance)) {
      EXPECT_EQ(outcome, DriftOutcome::inside) << "case " << i;
      EXPECT_EQ(std::get<SanisandState>(fused), pushed) << "case " << i;
      continue;
    }
    const auto reference = drift_correct(params, pushed, {});
    const bool failed = reference.info.status == Status::failed;
    EXPECT_EQ(outcome, failed ? DriftOutcome::failed : DriftOutcome::corrected) << "case " << i;
    EXPECT_EQ(std::get<SanisandState>(fused), failed ? pushed : reference.state) << "case " << i;
    corrected += failed ? 0 : 1;
  }
  EXPECT_GT(plastic, 50) << "the cases must exercise the plastic kernels";
  EXPECT_GT(corrected, 50) << "the cases must exercise the drift correction";
}

TEST(SanisandInput, PhysicalBoundsAreErrorsNamingTheParameter) {
  auto message_for = [](const std::map<std::string, double>& overrides) -> std::string {
    try {
      (void)sanisand_from_table("toyoura", overrides);
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::input);
      return e.what();
    }
    return "no error";
  };
  EXPECT_NE(message_for({{"nu", 0.5}}).find("nu"), std::string::npos);
  EXPECT_NE(message_for({{"nu", 0.5}}).find("[0, 0.5)"), std::string::npos);
  EXPECT_NE(message_for({{"m", 0.0}}).find("'m'"), std::string::npos);
  EXPECT_NE(message_for({{"c", 1.2}}).find("(0, 1]"), std::string::npos);
  EXPECT_NE(message_for({{"p_th_kpa", -1}}).find("p_th_kpa"), std::string::npos);
  EXPECT_NE(message_for({{"G0", 0}}).find("G0"), std::string::npos);
  EXPECT_NE(message_for({{"m", 1.0}}).find("c·M"), std::string::npos);
  EXPECT_NE(message_for({{"not_a_key", 1}}).find("not_a_key"), std::string::npos);
  EXPECT_THROW((void)sanisand_from_table("toyoura-dm04", {}, {.sf = true}), Error);
  EXPECT_THROW((void)sanisand_from_table("sand"), Error);
  std::vector<std::string> warnings;
  (void)sanisand_from_table("toyoura", {{"h0", 40.0}}, {}, &warnings);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("h0"), std::string::npos);
}

TEST(SanisandInput, PresetsMatchTheSpecTable) {
  const SanisandParams ottawa = sanisand_from_table("ottawa-f65");
  EXPECT_EQ(ottawa.p_at, 101.3e3);
  EXPECT_EQ(ottawa.h0, 4.6);
  EXPECT_EQ(ottawa.a, 8.0);
  EXPECT_EQ(ottawa.e_max, 0.8068);
  const SanisandParams dm04 = sanisand_from_table("toyoura-dm04");
  EXPECT_FALSE(dm04.overshooting);
  EXPECT_FALSE(dm04.sf);
  EXPECT_EQ(dm04.m, 0.01);
  EXPECT_EQ(dm04.A0, 0.704);
  const SanisandParams toyoura = sanisand_from_table("toyoura", {{"p_th_kpa", 12.0}});
  EXPECT_EQ(toyoura.p_th, 12e3);
  EXPECT_TRUE(toyoura.overshooting);
  EXPECT_EQ(toyoura.n_d, 0.7);
}

TEST(SanisandInput, InitialStateHelpers) {
  const SanisandParams params = sanisand_from_table("ottawa-f65");
  EXPECT_THROW((void)sanisand_initial_state(params, isotropic(0.0), 0.6), Error);
  EXPECT_THROW((void)sanisand_initial_state(params, isotropic(-1e3), 0.6), Error);
  EXPECT_THROW((void)sanisand_initial_state(params, isotropic(1e5), -0.1), Error);
  EXPECT_NEAR(void_ratio_from_relative_density(params, 0.77), 0.5842, 1e-3);  // the source's 0.5836
  EXPECT_THROW((void)void_ratio_from_relative_density(params, 1.5), Error);
  // K0 state: α at r, on the cone's axis.
  const Sym3 k0 = tensor::from_components(51e3, 51e3, 102e3, 0, 0, 0);
  const SanisandState s = sanisand_initial_state(params, k0, 0.5836);
  EXPECT_NEAR(yield_function(params, s.stress, s.alpha) / tensor::mean(s.stress),
              -std::sqrt(2.0 / 3.0) * params.m, 1e-14);
  EXPECT_EQ(s.alpha_in, s.alpha);
  EXPECT_EQ(s.liquefaction_factor, 0.0);
  EXPECT_EQ(s.p_in, 68e3);
  const MaterialModel model = params;
  const MaterialState any = initial_state(model, k0, 0.5836);
  EXPECT_NEAR(*state_variable(model, any, "alpha_zz"), s.alpha(2, 2), 0);
  EXPECT_FALSE(state_variable(model, any, "nonsense").has_value());
  EXPECT_NEAR(*yield_function_ratio(model, any), -std::sqrt(2.0 / 3.0) * params.m, 1e-14);
  const std::string dump = describe(any);
  EXPECT_NE(dump.find("102000"), std::string::npos) << dump;
  EXPECT_NE(dump.find("l = 0"), std::string::npos) << dump;
  EXPECT_NE(dump.find("alpha_in"), std::string::npos) << dump;
}
