// The metrics a calibration matches, on synthetic stage metrics whose answers are known.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "calibrate/evaluation.hpp"

namespace liquefy::calibrate {
namespace {

Target metric_target(Metric metric, double level, double goal) {
  Target target;
  target.metric = metric;
  target.level = level;
  target.members = {Member{}};
  target.members[0].target = goal;
  target.rel_tolerance = 0.1;
  return target;
}

/// A curve target of y against x through the data points (xs, ys), weights 1, tolerance 0.1.
Target curve_target(const std::string& x, const std::string& y, std::vector<double> xs,
                    std::vector<double> ys) {
  Target target;
  target.metric = Metric::curve;
  target.members = {Member{}};
  target.tolerance = 0.1;
  CurveData curve;
  curve.x = x;
  curve.y = y;
  curve.weights.assign(xs.size(), 1.0);
  curve.xs = std::move(xs);
  curve.ys = std::move(ys);
  target.curve = curve;
  return target;
}

/// A stage with half-cycle amplitudes 0.5, 1, 2, 4 %, γ_sf 0, 1, 3, 6 % and l 0.1, 0.3, 0.5, 0.7.
RunResult four_half_cycles() {
  RunResult run;
  lab::StageMetrics m;
  m.amplitude_per_half_cycle = {0.005, 0.01, 0.02, 0.04};
  m.gamma_sf_per_half_cycle = {0.0, 0.01, 0.03, 0.06};
  m.l_per_half_cycle = {0.1, 0.3, 0.5, 0.7};
  m.max_ru_per_half_cycle = {0.5, 0.9, 0.99, 1.0};
  m.min_strain_per_half_cycle = {0.0, -0.01, -0.005, -0.04};
  m.max_strain_per_half_cycle = {0.005, 0.004, 0.02, 0.02};
  m.options.amplitude_criteria = {0.03};
  m.cycles_to_amplitude = {1.5};  // the lab: reached in half-cycle 3
  m.options.gamma_sf_criteria = {0.06};
  m.cycles_to_gamma_sf = {1.5};
  m.half_cycles = 4;
  run.stages = {m};
  run.max_cycles = {40};
  return run;
}

TEST(CalibrateMetrics, CycleCountsAreTheLabsAndInterpolatedBetweenHalfCycles) {
  const RunResult run = four_half_cycles();
  const MemberResult n3 =
      member_result(metric_target(Metric::cycles_to_amplitude, 0.03, 2.0), 0, run, 10);
  ASSERT_TRUE(n3.value && n3.smooth);
  EXPECT_DOUBLE_EQ(*n3.value, 1.5);
  // 3 % lies halfway from 2 % (half-cycle 2) to 4 % (half-cycle 3): (3 − 1 + 0.5)/2.
  EXPECT_DOUBLE_EQ(*n3.smooth, 1.25);
  EXPECT_DOUBLE_EQ(n3.used, 1.25);
  EXPECT_NEAR(n3.residuals.at(0), (1.25 - 2.0) / 0.2, 1e-12);
  // At a half-cycle's own value the interpolation gives the lab's count.
  const MemberResult n4 =
      member_result(metric_target(Metric::cycles_to_amplitude, 0.04, 2.0), 0, run, 10);
  EXPECT_DOUBLE_EQ(*n4.smooth, 1.5);
}

TEST(CalibrateMetrics, SemifluidizedStrainAtALevelOfL) {
  const RunResult run = four_half_cycles();
  // l first reaches 0.6 in half-cycle 3 (γ_sf 6 %); interpolated halfway from (0.5, 3 %).
  const MemberResult g = member_result(metric_target(Metric::gamma_sf_at_l, 0.6, 0.06), 0, run, 10);
  ASSERT_TRUE(g.value && g.smooth);
  EXPECT_DOUBLE_EQ(*g.value, 0.06);
  EXPECT_NEAR(*g.smooth, 0.045, 1e-15);
  const MemberResult n = member_result(metric_target(Metric::cycles_to_l, 0.6, 1.0), 0, run, 10);
  EXPECT_DOUBLE_EQ(*n.value, 1.5);
  EXPECT_DOUBLE_EQ(*n.smooth, 1.25);
  const MemberResult sf =
      member_result(metric_target(Metric::cycles_to_gamma_sf, 0.06, 1.0), 0, run, 10);
  EXPECT_DOUBLE_EQ(*sf.value, 1.5);
  EXPECT_DOUBLE_EQ(*sf.smooth, 1.5);
}

TEST(CalibrateMetrics, ANonFiniteResultCountsAsMissingNotAsANaNForTheOptimiser) {
  // A curve target on a run whose y column holds a NaN where the data point falls.
  const Target target = curve_target("x", "y", {0.5}, {1.0});
  RunResult run;
  run.columns["x"] = {0.0, 1.0};
  run.columns["y"] = {0.0, std::nan("")};
  run.row_stage = {0, 0};
  const MemberResult r = member_result(target, 0, run, 10);
  ASSERT_EQ(r.residuals.size(), 1u);
  EXPECT_EQ(r.residuals[0], 10.0);
  EXPECT_FALSE(r.reached);
  EXPECT_NE(r.note.find("not finite"), std::string::npos) << r.note;
  // The same run with finite values is scored.
  run.columns["y"] = {0.0, 2.0};
  const MemberResult ok = member_result(target, 0, run, 10);
  EXPECT_TRUE(ok.reached);
  EXPECT_NEAR(ok.residuals.at(0), 0.0, 1e-12);
}

TEST(CalibrateMetrics, DoubleAmplitudeSlidesOverTwoHalfCycles) {
  RunResult run = four_half_cycles();
  // Peak-to-peak over half-cycles (0,1): 0.015; (1,2): 0.03; (2,3): 0.06.
  const MemberResult da =
      member_result(metric_target(Metric::cycles_to_double_amplitude, 0.045, 1.0), 0, run, 10);
  ASSERT_TRUE(da.smooth);
  EXPECT_DOUBLE_EQ(*da.smooth, (3.0 - 1.0 + 0.5) / 2.0);
  EXPECT_FALSE(da.value) << "the lab was not asked for this criterion";
}

TEST(CalibrateMetrics, NotReachedUsesTheCapForCyclesAndThePenaltyOtherwise) {
  const RunResult run = four_half_cycles();
  const MemberResult n =
      member_result(metric_target(Metric::cycles_to_amplitude, 0.1, 20.0), 0, run, 10);
  EXPECT_FALSE(n.reached);
  EXPECT_DOUBLE_EQ(n.used, 40.0);
  EXPECT_NEAR(n.residuals.at(0), (40.0 - 20.0) / 2.0, 1e-12);
  EXPECT_NE(n.note.find("40 cycles"), std::string::npos);
  const MemberResult g = member_result(metric_target(Metric::gamma_sf_at_l, 0.9, 0.06), 0, run, 10);
  EXPECT_FALSE(g.reached);
  EXPECT_DOUBLE_EQ(g.residuals.at(0), 10.0);
  RunResult failed;
  failed.error = "step 12 not solved";
  const MemberResult f = member_result(metric_target(Metric::final_l, 0.0, 0.5), 0, failed, 7);
  EXPECT_DOUBLE_EQ(f.residuals.at(0), 7.0);
  EXPECT_NE(f.note.find("step 12"), std::string::npos);
}

TEST(CalibrateMetrics, CurveInterpolatesOrMeasuresDistance) {
  RunResult run;
  run.stages = {lab::StageMetrics{}};
  run.columns["eps_a"] = {0.0, 0.01, 0.02};
  run.columns["q_kpa"] = {0.0, 100.0, 150.0};
  run.row_stage = {0, 0, 0};
  Target target = curve_target("eps_a", "q_kpa", {0.005, 0.015}, {60.0, 125.0});
  target.curve->x_scale = 0.01;
  target.curve->y_scale = 100.0;
  const MemberResult r = member_result(target, 0, run, 10);
  // Model at 0.5 %: 50 kPa (0.1 scaled off), at 1.5 %: 125 kPa (on it).
  ASSERT_EQ(r.residuals.size(), 2u);
  EXPECT_NEAR(r.residuals[0], -0.1 / 0.1, 1e-12);
  EXPECT_NEAR(r.residuals[1], 0.0, 1e-12);
  EXPECT_NEAR(*r.value, std::sqrt(0.01 / 2.0), 1e-12);
  target.curve->nearest = true;
  const MemberResult d = member_result(target, 0, run, 10);
  // (0.5, 0.6) in scaled units to the segment (0, 0)–(1, 1): |0.6 − 0.5|/√2.
  EXPECT_NEAR(d.residuals[0], 0.1 / std::sqrt(2.0) / 0.1, 1e-12);
}

}  // namespace
}  // namespace liquefy::calibrate
