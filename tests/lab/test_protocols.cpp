// Standard tests and multi-stage sequences on a linear elastic specimen: reversals land on
// their levels, amplitudes follow the closed forms, the state is carried across stages.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "lab/iso_error.hpp"
#include "lab_test_support.hpp"
#include "material/sanisand_table.hpp"

namespace liquefy::lab {
namespace {

using testing::elastic_test;
using testing::isotropic;
using testing::kShear;

struct Recorded {
  std::vector<StepRecord> steps;
  RunHooks hooks() {
    RunHooks h;
    h.on_step = [this](const StepRecord& r) { steps.push_back(r); };
    return h;
  }
};

TEST(LabProtocols, UndrainedCyclicTriaxialReversesOnQWithSeparateAmplitudes) {
  LabTest test = elastic_test(isotropic(100e3));
  Stage stage;
  stage.type = StageType::triaxial;
  stage.drainage = Drainage::undrained;
  stage.strain_increment = 3e-5;
  stage.reverse_high = 60e3;
  stage.reverse_low = -40e3;
  stage.max_cycles = 3;
  stage.key = "stage.0";
  test.stages = {stage};
  Recorded rec;
  const TestResult result = run_test(test, rec.hooks());
  const StageMetrics& m = result.stages.at(0);
  EXPECT_EQ(m.end_reason, "max_cycles");
  ASSERT_EQ(m.half_cycles, 6);
  const double a_comp = 60e3 / (3 * kShear);
  const double a_ext = 40e3 / (3 * kShear);
  EXPECT_NEAR(m.amplitude_per_half_cycle[0], a_comp, 1e-12);
  // max |ε_a| over half-cycle 1 includes its first step, just below the compression peak.
  EXPECT_NEAR(m.amplitude_per_half_cycle[1], std::max(a_ext, a_comp - 3e-5), 1e-12);
  EXPECT_NEAR(m.amplitude_per_half_cycle[2], a_comp, 1e-12);
  EXPECT_NEAR(m.double_amplitude_per_cycle.at(1), a_comp + a_ext, 1e-12);
  for (const auto& r : rec.steps) {
    const double q = r.stress(2) - r.stress(0);
    EXPECT_LE(q, 60e3 * (1 + 1e-9));
    EXPECT_GE(q, -40e3 * (1 + 1e-9));
    EXPECT_NEAR(r.strain.head<3>().sum(), 0.0, 1e-15);  // constant volume
    EXPECT_NEAR(r.stress.head<3>().mean(), 100e3, 1e-6);
    if (r.reversal) {
      EXPECT_TRUE(std::abs(q - 60e3) < 1e-6 || std::abs(q + 40e3) < 1e-6) << q;
    }
    // Elastic: Δu = −Δσ'_xx = G ε_a ⇒ r_u = q / (3 p0).
    EXPECT_NEAR(r.ru, q / 3.0 / 100e3, 1e-9);
  }
  EXPECT_DOUBLE_EQ(rec.steps.back().cycle, 2.5);  // the last step belongs to half-cycle 5
}

TEST(LabProtocols, SimpleShearCsrSetsTauFromVerticalStress) {
  LabTest test = elastic_test(tensor::from_components(51e3, 51e3, 102e3, 0, 0, 0));
  Stage stage;
  stage.type = StageType::simple_shear;
  stage.drainage = Drainage::undrained;
  stage.csr = 0.174;
  stage.max_cycles = 2;
  stage.strain_increment = 1e-5;
  test.stages = {stage};
  Recorded rec;
  const auto m = run_test(test, rec.hooks()).stages.at(0);
  const double gamma_sa = 0.174 * 102e3 / kShear;
  ASSERT_EQ(m.half_cycles, 4);
  EXPECT_NEAR(m.amplitude_per_half_cycle[3], gamma_sa, 1e-12);
  EXPECT_FALSE(m.cycles_to_amplitude[0]) << "γ_SA = 0.04 % never reaches 1 %";
  EXPECT_FALSE(m.cycles_to_liquefaction);
  EXPECT_NEAR(m.max_ru, 0.0, 1e-12);
  for (const auto& r : rec.steps) EXPECT_NEAR(r.stress(2), 102e3, 1e-6);
}

TEST(LabProtocols, DrainedMonotonicTriaxialLandsOnTheStrainTarget) {
  LabTest test = elastic_test(isotropic(100e3));
  Stage stage;
  stage.type = StageType::triaxial;
  stage.strain_increment = 3e-4;
  stage.target_strain = 0.01;
  stage.negative_first = true;  // extension
  test.stages = {stage};
  Recorded rec;
  const auto result = run_test(test, rec.hooks());
  EXPECT_EQ(result.stages[0].end_reason, "target");
  const auto& last = rec.steps.back();
  EXPECT_NEAR(last.strain(2), -0.01, 1e-15);
  EXPECT_NEAR(last.stress(2) - 100e3, -testing::young() * 0.01, 1e-3);
  EXPECT_NEAR(last.stress(0), 100e3, 1e-3);
  EXPECT_EQ(rec.steps.size(), 35u);  // initial + 33 full steps + the landing step
}

TEST(LabProtocols, MultiStageCarriesStateThroughReconsolidation) {
  LabTest test = elastic_test(tensor::from_components(51e3, 51e3, 102e3, 0, 0, 0));
  Stage shear;
  shear.type = StageType::simple_shear;
  shear.drainage = Drainage::undrained;
  shear.target_strain = 2e-3;
  shear.strain_increment = 1e-4;
  Stage recon;
  recon.type = StageType::reconsolidation;
  recon.target_sigma_v = 120e3;
  recon.stress_increment = 1e3;
  Stage second = shear;
  second.negative_first = true;
  test.stages = {shear, recon, second};
  Recorded rec;
  const auto result = run_test(test, rec.hooks());
  ASSERT_EQ(result.stages.size(), 3u);
  const Voigt6 final = tensor::to_voigt_stress(material::stress(result.final_state));
  // Reconsolidation removed τ and raised σ'_v oedometrically; the second shear starts there.
  EXPECT_NEAR(final(2), 120e3, 1e-3);
  EXPECT_NEAR(final(5), -kShear * 2e-3, 1e-3);
  const double constrained = testing::kBulk + 4.0 / 3.0 * kShear;
  EXPECT_NEAR(rec.steps.back().strain(2), 18e3 / constrained, 1e-12);
  EXPECT_EQ(rec.steps.back().stage, 2);
  EXPECT_EQ(result.stages[1].steps, 90);  // max(|Δσ_v| = 18, |τ| = 90 kPa) / 1 kPa
}

TEST(LabProtocols, UnreachableAmplitudeIsReportedNotLooped) {
  LabTest test = elastic_test(isotropic(100e3));
  Stage stage;
  stage.type = StageType::triaxial;
  stage.reverse_high = 500e3;  // needs ε_a = 0.37 % elastically
  stage.reverse_low = -500e3;
  stage.max_strain = 0.00205;
  stage.strain_increment = 1e-4;
  stage.key = "stage.0";
  test.stages = {stage};
  Recorded rec;
  try {
    run_test(test, rec.hooks());
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::input);
    EXPECT_EQ(e.context().key, "stage.0.q_amplitude_kpa");
    EXPECT_NE(e.message().find("half-cycle 1"), std::string::npos) << e.what();
  }
  EXPECT_EQ(rec.steps.size(), 22u) << "the recorder saw every accepted step";
}

TEST(LabProtocols, CancellationEndsTheRunBetweenSteps) {
  LabTest test = elastic_test(isotropic(100e3));
  Stage stage;
  stage.type = StageType::torsional;
  stage.drainage = Drainage::undrained;
  stage.csr = 0.2;
  stage.max_cycles = 100;
  test.stages = {stage, stage};
  Recorded rec;
  RunHooks hooks = rec.hooks();
  hooks.cancelled = [&] { return rec.steps.size() > 10; };
  const auto result = run_test(test, hooks);
  EXPECT_TRUE(result.cancelled);
  EXPECT_EQ(result.steps, 10);
  EXPECT_EQ(result.stages.size(), 1u);
  EXPECT_EQ(result.stages[0].end_reason, "cancelled");
}

TEST(LabProtocols, StopCriterionEndsACyclicStage) {
  LabTest test = elastic_test(isotropic(100e3));
  Stage stage;
  stage.type = StageType::torsional;
  stage.drainage = Drainage::drained;
  stage.strain_amplitude = 0.004;
  stage.max_cycles = 10;
  stage.strain_increment = 1e-4;
  stage.stop.gamma_sa = 0.00305;
  test.stages = {stage};
  const auto result = run_test(test, {});
  EXPECT_EQ(result.stages[0].end_reason, "stop.gamma_sa");
  EXPECT_EQ(result.steps, 31);  // the first step with |γ| ≥ 0.305 %
}

TEST(LabProtocols, StopAtHalfCycleEndFinishesTheRunningHalfCycle) {
  LabTest test = elastic_test(isotropic(100e3));
  Stage stage;
  stage.type = StageType::torsional;
  stage.drainage = Drainage::drained;
  stage.strain_amplitude = 0.004;
  stage.max_cycles = 10;
  stage.strain_increment = 1e-4;
  stage.stop.gamma_sa = 0.00305;
  stage.stop.at_half_cycle_end = true;
  test.stages = {stage};
  const auto result = run_test(test, {});
  const StageMetrics& m = result.stages[0];
  EXPECT_EQ(m.end_reason, "stop.gamma_sa");
  EXPECT_EQ(result.steps, 40) << "on to the reversal at γ = 0.4 %";
  EXPECT_EQ(m.half_cycles, 1);
  ASSERT_TRUE(m.stop_half_cycle);
  EXPECT_EQ(*m.stop_half_cycle, 0);
}

// A criterion met on the very step that lands on the reversal level belongs to the
// half-cycle that step closes: the stage ends there, with or without at_half_cycle_end,
// and the half-cycle's metrics are the ones reported at the stop.
TEST(LabProtocols, StopMetOnTheReversalStepBelongsToTheHalfCycleItCloses) {
  for (const bool at_half_cycle_end : {false, true}) {
    LabTest test = elastic_test(isotropic(100e3));
    Stage stage;
    stage.type = StageType::torsional;
    stage.drainage = Drainage::drained;
    stage.strain_amplitude = 0.00405;  // step 41 lands on it (half a step)
    stage.max_cycles = 10;
    stage.strain_increment = 1e-4;
    stage.stop.gamma_sa = 0.00404;  // 0.4 % after step 40: met only by the landing step
    stage.stop.at_half_cycle_end = at_half_cycle_end;
    test.stages = {stage};
    const auto result = run_test(test, {});
    const StageMetrics& m = result.stages[0];
    EXPECT_EQ(m.end_reason, "stop.gamma_sa");
    EXPECT_EQ(result.steps, 41) << "the reversal step at γ = 0.405 %";
    EXPECT_EQ(m.half_cycles, 1);
    ASSERT_TRUE(m.stop_half_cycle);
    EXPECT_EQ(*m.stop_half_cycle, 0);
    ASSERT_EQ(m.amplitude_per_half_cycle.size(), 1u);
    EXPECT_NEAR(m.amplitude_per_half_cycle[0], 0.00405, 1e-12);
  }
}

/// The progress values a run reports (RunHooks::on_progress).
std::vector<double> progress_of(const LabTest& test) {
  std::vector<double> values;
  RunHooks hooks;
  hooks.on_progress = [&values](double f) { values.push_back(f); };
  (void)run_test(test, hooks);
  return values;
}

void expect_monotone_to_one(const std::vector<double>& values) {
  ASSERT_FALSE(values.empty());
  for (std::size_t i = 1; i < values.size(); ++i) EXPECT_GE(values[i], values[i - 1]) << i;
  EXPECT_EQ(values.back(), 1.0) << "a finished run reads 100 %";
}

TEST(LabProtocols, ProgressFollowsTheStopCriterionNotMaxCycles) {
  LabTest test = elastic_test(isotropic(100e3));
  Stage stage;
  stage.type = StageType::torsional;
  stage.drainage = Drainage::drained;
  stage.strain_amplitude = 0.004;
  stage.max_cycles = 1000;  // N / max_cycles would read 0.05 % at the end
  stage.strain_increment = 1e-5;
  stage.stop.gamma_da = 0.0079;  // after 400 + 790 steps
  test.stages = {stage};
  const std::vector<double> values = progress_of(test);
  expect_monotone_to_one(values);
  // Samples at steps 256, 512, 768, 1024; at 1024 γ = 0.4 % − 0.624 % and the running double
  // amplitude is 0.624 % of 0.79 %.
  ASSERT_EQ(values.size(), 5u);
  EXPECT_NEAR(values[3], 0.00624 / 0.0079, 1e-9);
}

TEST(LabProtocols, ProgressOfAStressTargetFollowsQ) {
  LabTest test = elastic_test(isotropic(100e3));
  Stage stage;
  stage.type = StageType::triaxial;
  stage.drainage = Drainage::drained;
  stage.strain_increment = 1e-5;
  stage.target_q = testing::young() * 1e-2;  // q = E ε_a: 1000 steps
  test.stages = {stage};
  const std::vector<double> values = progress_of(test);
  expect_monotone_to_one(values);
  ASSERT_EQ(values.size(), 4u);  // steps 256, 512, 768 and the end
  EXPECT_NEAR(values[0], 0.256, 1e-6);
  EXPECT_NEAR(values[2], 0.768, 1e-6);
}

TEST(LabProtocols, EveryStageEndIsReportedSoAFinishedRunReadsFullProgress) {
  // 100 + 100 steps: no in-stage sample (every 256 steps) at all, examples/lab/15's case.
  LabTest test = elastic_test(isotropic(100e3));
  Stage stage;
  stage.type = StageType::triaxial;
  stage.drainage = Drainage::drained;
  stage.strain_increment = 1e-5;
  stage.target_strain = 1e-3;
  test.stages = {stage, stage};
  const std::vector<double> values = progress_of(test);
  expect_monotone_to_one(values);
  EXPECT_EQ(values, (std::vector<double>{0.5, 1.0}));
}

TEST(LabProtocols, DoubleAmplitudeStopsACyclicStage) {
  LabTest test = elastic_test(isotropic(100e3));
  Stage stage;
  stage.type = StageType::torsional;
  stage.drainage = Drainage::drained;
  stage.strain_amplitude = 0.004;
  stage.max_cycles = 10;
  stage.strain_increment = 1e-4;
  stage.stop.gamma_da = 0.00695;  // +0.4 % then down to −0.3 % (−0.295 %: round-off)
  test.stages = {stage};
  const auto result = run_test(test, {});
  EXPECT_EQ(result.stages[0].end_reason, "stop.gamma_da");
  EXPECT_EQ(result.steps, 40 + 70);
}

/// SANISAND-Sf's first semifluidized entry: p_in starts at p0, so a loose sample that falls
/// below p_th on its first loading grows l with p_cyc = (p0/p_inr)^a (≈ 3000 for Ottawa F-65:
/// (68/25)^8). The source's rule is kept; the metrics report it.
TEST(LabProtocols, FirstSemifluidizedEntryBeforeAnyReversalIsReported) {
  const material::SanisandParams ottawa = material::sanisand_from_table("ottawa-f65");
  auto run = [&](const material::SanisandParams& params) {
    LabTest test{params, tensor::from_components(51e3, 51e3, 102e3, 0, 0, 0), 0.79, {}, {}, {}};
    Stage stage;
    stage.type = StageType::simple_shear;
    stage.drainage = Drainage::undrained;
    stage.strain_increment = 1e-4;
    stage.target_strain = 0.05;
    test.stages = {stage};
    return run_test(test, {}).stages.at(0);
  };
  const StageMetrics m = run(ottawa);
  ASSERT_TRUE(m.first_semifluidized);
  const SemifluidizedEntry& entry = *m.first_semifluidized;
  EXPECT_TRUE(entry.p_in_near_p0);
  EXPECT_NEAR(entry.p_in, 68e3, 1.0);
  EXPECT_NEAR(entry.p_cyc, std::pow(entry.p_in / ottawa.p_inr, ottawa.a), 1e-9 * entry.p_cyc);
  EXPECT_GT(entry.p_cyc, 2900.0);
  // That p_cyc saturates l: with a = 0 (p_cyc = 1) the same test ends far lower.
  material::SanisandParams no_cyclic_factor = ottawa;
  no_cyclic_factor.a = 0.0;
  const StageMetrics reference = run(no_cyclic_factor);
  EXPECT_GT(m.final_l, 0.7);
  EXPECT_LT(reference.final_l, 0.5 * m.final_l);
}

TEST(LabProtocols, GeneralStageRunsItsConditions) {
  LabTest test = elastic_test(isotropic(100e3));
  Stage stage;
  stage.type = StageType::general;
  stage.conditions = {stress_component(0, 1e3), stress_component(1, 1e3), stress_component(2, 1e3),
                      strain_component(3, 0),   strain_component(4, 0),   strain_component(5, 0)};
  stage.steps = 20;
  test.stages = {stage};
  const auto result = run_test(test, {});
  const Sym3 s = material::stress(result.final_state);
  EXPECT_NEAR(tensor::mean(s), 120e3, 1e-3);
  EXPECT_EQ(result.stages[0].end_reason, "steps");
}

}  // namespace
}  // namespace liquefy::lab

namespace liquefy::lab {
namespace {

TEST(LabIsoError, LinearElasticityHasNoIntegrationError) {
  const auto model = testing::elastic_model();
  const auto start = testing::elastic_state(testing::isotropic(100e3));
  const auto map = iso_error_map(model, start, {},
                                 {.max_strain = 1e-3, .points = 5, .reference_increment = 1e-5});
  ASSERT_EQ(map.size(), 25u);
  EXPECT_DOUBLE_EQ(map.front().d_eps_a, -1e-3);
  EXPECT_DOUBLE_EQ(map.back().d_eps_r, 1e-3);
  for (const auto& point : map) {
    EXPECT_LT(point.error, 1e-12) << point.d_eps_a << " " << point.d_eps_r;
    EXPECT_FALSE(point.failed);
  }
}

}  // namespace
}  // namespace liquefy::lab
