// results.csv's rows (StepDecimator): by default every step of a run at the default increment
// and a thinned record of a fine one, `every` and change criteria as documented, and the
// events — reversals, the step r_u first reaches its threshold, the stage ends — always kept.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "lab/output.hpp"
#include "lab_test_support.hpp"

namespace liquefy::lab {
namespace {

using testing::elastic_test;
using testing::isotropic;
using testing::kShear;

struct Rows {
  std::vector<StepRecord> all, kept;
};

/// Runs `lab_case`, returning every step and the steps the decimator kept.
Rows run_rows(const LabCase& lab_case) {
  Rows rows;
  StepDecimator decimator(lab_case, [&rows](const StepRecord& r) { rows.kept.push_back(r); });
  RunHooks hooks;
  hooks.on_step = [&](const StepRecord& r) {
    rows.all.push_back(r);
    decimator.record(r);
  };
  (void)run_test(lab_case.test, hooks);
  decimator.close();
  return rows;
}

std::vector<long> steps_of(const std::vector<StepRecord>& records) {
  std::vector<long> steps;
  for (const auto& r : records) steps.push_back(r.step);
  return steps;
}

/// 0, n, 2n, ... up to `last`, then `last` (a stage's last step is always a row; the target is
/// landed on by a last fractional step when round-off leaves the strain just short of it).
std::vector<long> multiples_and_last(long n, long last) {
  std::vector<long> steps;
  for (long s = 0; s <= last; s += n) steps.push_back(s);
  if (steps.back() != last) steps.push_back(last);
  return steps;
}

/// Drained torsion of the elastic specimen to γ = `strain`: τ = G γ.
LabCase monotonic_shear(double increment, double strain) {
  LabCase lab_case;
  lab_case.test = elastic_test(isotropic(100e3));
  Stage stage;
  stage.type = StageType::torsional;
  stage.drainage = Drainage::drained;
  stage.strain_increment = increment;
  stage.target_strain = strain;
  lab_case.test.stages = {stage};
  return lab_case;
}

TEST(LabOutput, TheDefaultKeepsEveryStepAtTheDefaultIncrement) {
  const Rows rows = run_rows(monotonic_shear(1e-5, 2e-3));
  ASSERT_GE(rows.all.size(), 201u);
  EXPECT_EQ(steps_of(rows.kept), steps_of(rows.all));
}

TEST(LabOutput, TheDefaultThinsAFineIncrementByStressChange) {
  // Δτ = G Δγ = 0.45 Pa per step: the 0.1 kPa default keeps the first step of every 223
  // (222 steps give 99.9 Pa); the strain (5e-6 = 500 steps) never decides first.
  const Rows rows = run_rows(monotonic_shear(1e-8, 1e-4));
  ASSERT_GE(rows.all.size(), 10001u);
  EXPECT_EQ(steps_of(rows.kept), multiples_and_last(223, rows.all.back().step));
  EXPECT_NEAR(kShear * 1e-8 * 223, 100.35, 1e-9);
}

TEST(LabOutput, EveryAloneKeepsEveryNthStepAndTheStageEnd) {
  LabCase lab_case = monotonic_shear(1e-7, 1e-4);
  lab_case.output = {.every = 7, .strain_change = 0.0, .stress_change = 0.0};
  const Rows rows = run_rows(lab_case);
  EXPECT_EQ(steps_of(rows.kept), multiples_and_last(7, rows.all.back().step));
}

TEST(LabOutput, AStrainChangeKeepsARowPerThatMuchStrain) {
  LabCase lab_case = monotonic_shear(1e-7, 1e-4);
  lab_case.output = {.every = 0, .strain_change = 1e-6, .stress_change = 0.0};
  const Rows rows = run_rows(lab_case);
  // 10 × 1e-7 per row, round-off aside (the threshold's relative slack).
  EXPECT_EQ(steps_of(rows.kept), multiples_and_last(10, rows.all.back().step));
}

TEST(LabOutput, ReversalsTheLiquefactionStepAndStageEndsAreAlwaysKept) {
  // Undrained cyclic triaxial of the elastic specimen: r_u = q / (3 p0), so a threshold of
  // 0.1 is first reached at q = 30 kPa, between the reversals at ±60 / −40 kPa.
  LabCase lab_case;
  lab_case.test = elastic_test(isotropic(100e3));
  Stage stage;
  stage.type = StageType::triaxial;
  stage.drainage = Drainage::undrained;
  stage.strain_increment = 1e-6;
  stage.reverse_high = 60e3;
  stage.reverse_low = -40e3;
  stage.max_cycles = 2;
  stage.metrics.ru_threshold = 0.1;
  stage.key = "stage.0";
  lab_case.test.stages = {stage, stage};
  lab_case.output = {.every = 1'000'000, .strain_change = 0.0, .stress_change = 0.0};
  const Rows rows = run_rows(lab_case);
  std::vector<long> expected{0};
  for (std::size_t k = 0; k < lab_case.test.stages.size(); ++k) {
    const int stage_index = static_cast<int>(k);
    auto first_liquefied = std::find_if(rows.all.begin(), rows.all.end(), [&](const StepRecord& r) {
      return r.stage == stage_index && r.ru >= 0.1;
    });
    ASSERT_NE(first_liquefied, rows.all.end());
    std::vector<long> stage_rows{first_liquefied->step};
    long last = 0;
    for (const auto& r : rows.all) {
      if (r.stage != stage_index || r.step == 0) continue;
      if (r.reversal) stage_rows.push_back(r.step);
      last = r.step;
    }
    stage_rows.push_back(last);
    std::sort(stage_rows.begin(), stage_rows.end());
    stage_rows.erase(std::unique(stage_rows.begin(), stage_rows.end()), stage_rows.end());
    expected.insert(expected.end(), stage_rows.begin(), stage_rows.end());
  }
  EXPECT_EQ(steps_of(rows.kept), expected);
  EXPECT_EQ(std::count_if(rows.kept.begin(), rows.kept.end(),
                          [](const StepRecord& r) { return r.reversal; }),
            8);  // 2 cycles × 2 reversals × 2 stages
}

}  // namespace
}  // namespace liquefy::lab
