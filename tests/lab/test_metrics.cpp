// Cycle metrics on synthetic signals whose answers are known by construction.
#include <gtest/gtest.h>

#include <cmath>

#include "lab/metrics.hpp"

namespace liquefy::lab {
namespace {

/// A triangle wave in strain with reversals at ±amplitudes[k], sampled every `dstrain`.
struct Signal {
  CycleMetrics metrics;
  long step = 0;
  double strain = 0.0;

  void ramp_to(double target, double dstrain, double p, double ru = 0.0, double l = 0.0) {
    const double direction = target > strain ? 1.0 : -1.0;
    while (direction * (target - strain) > 1e-12) {
      strain += direction * std::min(dstrain, std::abs(target - strain));
      metrics.add({++step, strain, strain, p, ru, l});
    }
  }
};

TEST(LabMetrics, HalfCycleAmplitudesAndCyclesToCriteria) {
  Signal s{CycleMetrics({}, 100e3)};
  const std::vector<double> peaks{0.005, -0.008, 0.012, -0.02, 0.035, -0.045};
  for (double peak : peaks) {
    s.ramp_to(peak, 1e-4, 80e3);
    s.metrics.reversal();
  }
  const StageMetrics m = s.metrics.finish("max_cycles");
  ASSERT_EQ(m.half_cycles, 6);
  ASSERT_EQ(m.amplitude_per_half_cycle.size(), 6u);
  for (std::size_t k = 0; k < peaks.size(); ++k) {
    EXPECT_NEAR(m.amplitude_per_half_cycle[k], std::abs(peaks[k]), 1e-12);
  }
  // |strain| first reaches 1 % in half-cycle 2 (0-based): two half-cycles completed, N = 1.
  ASSERT_TRUE(m.cycles_to_amplitude[0]);
  EXPECT_DOUBLE_EQ(*m.cycles_to_amplitude[0], 1.0);
  ASSERT_TRUE(m.cycles_to_amplitude[1]);  // 3 % in half-cycle 4
  EXPECT_DOUBLE_EQ(*m.cycles_to_amplitude[1], 2.0);
  EXPECT_FALSE(m.cycles_to_amplitude[2]) << "5 % is never reached: null, not a number";
  ASSERT_EQ(m.double_amplitude_per_cycle.size(), 3u);
  EXPECT_NEAR(m.double_amplitude_per_cycle[0], 0.013, 1e-12);
  EXPECT_NEAR(m.double_amplitude_per_cycle[2], 0.08, 1e-12);
  ASSERT_EQ(m.reversal_steps.size(), 6u);
  EXPECT_EQ(m.reversal_steps[0], 50);  // 0.005 / 1e-4 steps
  EXPECT_FALSE(m.cycles_to_liquefaction);
}

TEST(LabMetrics, SemifluidizedStrainCountsOnlyStepsBelowThreshold) {
  MetricsOptions options;
  options.p_th = 10e3;
  CycleMetrics metrics(options, 100e3);
  // Half-cycle 0: 100 steps of 1e-4, the last 30 below p_th.
  double gamma = 0.0;
  for (int i = 1; i <= 100; ++i) {
    gamma += 1e-4;
    metrics.add({i, gamma, gamma, i > 70 ? 5e3 : 50e3, 0.5, 0.1});
  }
  metrics.reversal();
  // Half-cycle 1: back by 200 steps, below p_th throughout.
  for (int i = 1; i <= 200; ++i) {
    gamma -= 1e-4;
    metrics.add({100 + i, gamma, gamma, 2e3, 0.9, 0.2});
  }
  const StageMetrics m = metrics.finish("cancelled");
  ASSERT_EQ(m.gamma_sf_per_half_cycle.size(), 2u);
  EXPECT_NEAR(m.gamma_sf_per_half_cycle[0], 30 * 1e-4, 1e-12);
  EXPECT_NEAR(m.gamma_sf_per_half_cycle[1], 200 * 1e-4, 1e-12);
  EXPECT_EQ(m.half_cycles, 1);  // the running half-cycle did not end in a reversal
  EXPECT_TRUE(m.double_amplitude_per_cycle.empty());
  EXPECT_DOUBLE_EQ(m.min_p, 2e3);
  EXPECT_DOUBLE_EQ(m.final_l, 0.2);
  // p = 2 kPa ≤ 0.01 · 100 kPa is false; r_u never reaches 0.98: no initial liquefaction.
  EXPECT_FALSE(m.cycles_to_liquefaction);
}

TEST(LabMetrics, InitialLiquefactionByPorepressureOrByMeanStress) {
  CycleMetrics by_ru({}, 100e3);
  by_ru.add({1, 0.001, 0.001, 50e3, 0.5, 0});
  by_ru.reversal();
  by_ru.add({2, 0.0, 0.0, 3e3, 0.97, 0});
  by_ru.add({3, -0.001, -0.001, 2e3, 0.981, 0});
  const auto a = by_ru.finish("target");
  ASSERT_TRUE(a.cycles_to_liquefaction);
  EXPECT_DOUBLE_EQ(*a.cycles_to_liquefaction, 0.5);
  EXPECT_EQ(*a.liquefaction_step, 3);

  CycleMetrics by_p({}, 100e3);
  by_p.add({1, 0.001, 0.001, 0.9e3, 0.2, 0});
  const auto b = by_p.finish("target");
  ASSERT_TRUE(b.cycles_to_liquefaction);
  EXPECT_DOUBLE_EQ(*b.cycles_to_liquefaction, 0.0);

  // A low-stress cut-off at 2.026 kPa holds p above 0.01 p0 and r_u below 0.98: p at the
  // cut-off is the liquefied state; just above it is not.
  MetricsOptions cut;
  cut.p_floor = 2026.0;
  CycleMetrics by_floor(cut, 100e3);
  by_floor.add({1, 0.001, 0.001, 2030.0, 0.975, 0});
  by_floor.reversal();
  by_floor.add({2, 0.0, 0.0, 2026.0, 0.976, 0});
  const auto c = by_floor.finish("target");
  ASSERT_TRUE(c.cycles_to_liquefaction);
  EXPECT_EQ(*c.liquefaction_step, 2);
  CycleMetrics without_floor({}, 100e3);
  without_floor.add({1, 0.0, 0.0, 2026.0, 0.976, 0});
  EXPECT_FALSE(without_floor.finish("target").cycles_to_liquefaction);
}

TEST(LabMetrics, DoubleAmplitudeAndSemifluidizedCriteriaSlideWithTheHalfCycles) {
  MetricsOptions options;
  options.double_amplitude_criteria = {0.01, 0.03};
  options.gamma_sf_criteria = {0.012};
  Signal s{CycleMetrics(options, 100e3)};
  // Peaks +0.4 %, −0.7 %, +2.4 %: peak-to-peak 1.1 % over half-cycles (0, 1), 3.1 % over (1, 2).
  s.ramp_to(0.004, 1e-4, 80e3, 0.1, 0.05);
  s.metrics.reversal();
  s.ramp_to(-0.007, 1e-4, 5e3, 0.5, 0.2);  // below p_th = 10 kPa: 1.1 % of γ_sf
  s.metrics.reversal();
  s.ramp_to(0.024, 1e-4, 5e3, 0.9, 0.4);
  const StageMetrics m = s.metrics.finish("cancelled");
  // γ_DA first reaches 1 % in half-cycle 1 (one half-cycle completed), 3 % in half-cycle 2.
  ASSERT_TRUE(m.cycles_to_double_amplitude[0] && m.cycles_to_double_amplitude[1]);
  EXPECT_DOUBLE_EQ(*m.cycles_to_double_amplitude[0], 0.5);
  EXPECT_DOUBLE_EQ(*m.cycles_to_double_amplitude[1], 1.0);
  // A half-cycle's γ_sf reaches 1.2 % only in half-cycle 2 (half-cycle 1 gives 1.1 %).
  ASSERT_TRUE(m.cycles_to_gamma_sf[0]);
  EXPECT_DOUBLE_EQ(*m.cycles_to_gamma_sf[0], 1.0);
  EXPECT_EQ(m.l_per_half_cycle, (std::vector<double>{0.05, 0.2, 0.4}));
  EXPECT_EQ(m.max_ru_per_half_cycle, (std::vector<double>{0.1, 0.5, 0.9}));
  EXPECT_NEAR(m.min_strain_per_half_cycle[1], -0.007, 1e-12);
  EXPECT_NEAR(m.max_strain_per_half_cycle[2], 0.024, 1e-12);
}

TEST(LabMetrics, StopIsMarkedInItsHalfCycleOnce) {
  Signal s{CycleMetrics({}, 100e3)};
  s.ramp_to(0.004, 1e-4, 80e3);
  s.metrics.reversal();
  s.ramp_to(-0.002, 1e-4, 80e3);
  s.metrics.mark_stop();
  s.ramp_to(-0.004, 1e-4, 80e3);
  s.metrics.mark_stop();  // the first mark is kept
  s.metrics.reversal();
  const StageMetrics m = s.metrics.finish("stop.l");
  ASSERT_TRUE(m.stop_half_cycle);
  EXPECT_EQ(*m.stop_half_cycle, 1);
}

TEST(LabMetrics, ReversalWithoutStepsIsNotAHalfCycle) {
  CycleMetrics metrics({}, 100e3);
  metrics.reversal();
  metrics.add({1, 0.001, 0.001, 50e3, 0, 0});
  metrics.reversal();
  metrics.reversal();
  EXPECT_EQ(metrics.half_cycles(), 1);
  const auto m = metrics.finish("max_cycles");
  EXPECT_EQ(m.amplitude_per_half_cycle.size(), 1u);
}

}  // namespace
}  // namespace liquefy::lab
