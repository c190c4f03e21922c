#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>

#include "continuum/motion.hpp"
#include "core/error.hpp"

using namespace liquefy;
using namespace liquefy::continuum;

TEST(Motion, RampedSineEnvelope) {
  const TimeSeries a =
      ramped_sine({.amplitude = 2.0, .frequency = 1.0, .cycles = 16, .ramp_cycles = 4, .dt = 1e-3});
  EXPECT_NEAR(a.duration(), 16.0, 1e-12);
  EXPECT_NEAR(a.at(8.25), 2.0, 1e-9);             // plateau peak
  EXPECT_NEAR(a.at(2.25), 2.0 * 2.25 / 4, 1e-3);  // on the ramp
  EXPECT_NEAR(a.at(15.75), -2.0 * 0.25 / 4, 1e-3);
}

TEST(Motion, BaselineCorrectionEndsAtRest) {
  TimeSeries a =
      ramped_sine({.amplitude = 1.0, .frequency = 1.0, .cycles = 5, .ramp_cycles = 1, .dt = 1e-3});
  for (double& v : a.value) v += 0.01;  // an offset that would make velocity drift
  const TimeSeries c = baseline_correct(a);
  const TimeSeries v = integrate(c);
  const TimeSeries d = integrate(v);
  EXPECT_NEAR(v.value.back(), 0.0, 1e-12);
  EXPECT_NEAR(d.value.back(), 0.0, 1e-12);
  EXPECT_GT(std::abs(integrate(integrate(a)).value.back()), 0.1);
}

TEST(Motion, LowPassKeepsLowAndRemovesHighFrequencies) {
  TimeSeries s;
  const double dt = 1e-3;
  for (int i = 0; i <= 4000; ++i) {
    const double t = i * dt;
    s.time.push_back(t);
    s.value.push_back(std::sin(2 * std::numbers::pi * 2 * t) +
                      std::sin(2 * std::numbers::pi * 100 * t));
  }
  const TimeSeries f = low_pass(s, 25.0);
  double err = 0;
  for (int i = 1000; i <= 3000; ++i)
    err = std::max(err, std::abs(f.value[i] - std::sin(2 * std::numbers::pi * 2 * s.time[i])));
  EXPECT_LT(err, 0.01);
  EXPECT_THROW(low_pass(s, 600.0), Error);
}

TEST(Motion, SpectrumOfAStepMatchesClosedForm) {
  // Step base acceleration a0: the damped oscillator overshoots to x_max = (a0/ω²)(1 +
  // e^{−πξ/√(1−ξ²)}).
  TimeSeries step;
  for (int i = 0; i <= 20000; ++i) {
    step.time.push_back(i * 1e-3);
    step.value.push_back(i == 0 ? 0.0 : 1.0);
  }
  const double xi = 0.05;
  const auto sa = response_spectrum(step, {0.2, 0.5, 1.0}, xi);
  const double overshoot = 1 + std::exp(-std::numbers::pi * xi / std::sqrt(1 - xi * xi));
  for (double v : sa) EXPECT_NEAR(v, overshoot, 2e-3);
}

TEST(Motion, SpectrumAtResonanceMatchesSteadyState) {
  // Long harmonic input at the oscillator's period: S_a → a0 / (2ξ) (steady-state amplification).
  const double xi = 0.05, f = 2.0;
  TimeSeries a;
  for (int i = 0; i <= 60000; ++i) {
    a.time.push_back(i * 1e-3);
    a.value.push_back(std::sin(2 * std::numbers::pi * f * i * 1e-3));
  }
  const double sa = response_spectrum(a, {1.0 / f}, xi).front();
  EXPECT_NEAR(sa, 1.0 / (2 * xi), 0.01 / (2 * xi));
}

TEST(Motion, CsvRejectsNonMonotonicTime) {
  const auto path = std::filesystem::temp_directory_path() / "liquefy_motion_bad.csv";
  {
    std::ofstream out(path);
    out << "time_s,acc_g\n0,0\n0.01,0.1\n0.01,0.2\n";
  }
  try {
    read_motion_csv(path, "motion.file");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::input);
    EXPECT_EQ(e.context().key, "motion.file");
  }
  {
    std::ofstream out(path);
    out << "time_s,acc_g\n0,0\n0.01,0.1\n0.02,0.2\n";
  }
  const TimeSeries ok = read_motion_csv(path, "motion.file", 9.81);
  EXPECT_NEAR(ok.at(0.015), 0.15 * 9.81, 1e-12);
  std::filesystem::remove(path);
}

TEST(Motion, ResampleGivesTheLinearInterpolantOnAUniformGrid) {
  // Uneven steps of a piecewise-linear record: resampling at 0.01 s keeps its values there.
  const TimeSeries uneven{{0.0, 0.013, 0.02, 0.037, 0.05}, {0.0, 1.3, 2.0, 3.7, 5.0}};
  const TimeSeries even = resample(uneven, 0.01);
  ASSERT_EQ(even.time.size(), 6u);
  for (std::size_t i = 0; i < even.time.size(); ++i) {
    EXPECT_NEAR(even.time[i], 0.01 * static_cast<double>(i), 1e-15);
    EXPECT_NEAR(even.value[i], 100.0 * even.time[i], 1e-12);
  }
}
