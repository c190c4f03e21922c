#include "continuum/motion.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include "core/error.hpp"

namespace liquefy::continuum {

double TimeSeries::at(double t) const {
  if (time.empty()) return 0.0;
  if (t <= time.front()) return value.front();
  if (t >= time.back()) return value.back();
  const auto it = std::upper_bound(time.begin(), time.end(), t);
  const std::size_t i = static_cast<std::size_t>(it - time.begin());
  const double w = (t - time[i - 1]) / (time[i] - time[i - 1]);
  return value[i - 1] + w * (value[i] - value[i - 1]);
}

void TimeSeries::validate(const std::string& key) const {
  if (time.size() != value.size() || time.size() < 2) {
    throw input_error("a motion needs at least two samples of time and value", {.key = key});
  }
  for (std::size_t i = 1; i < time.size(); ++i) {
    if (!(time[i] > time[i - 1])) {
      throw input_error(
          fmt::format("motion time is not strictly increasing at sample {} (t = {} after {})", i,
                      time[i], time[i - 1]),
          {.key = key,
           .value = fmt::format("{}", time[i]),
           .allowed = fmt::format("> {}", time[i - 1])});
    }
  }
}

TimeSeries ramped_sine(const RampedSine& s) {
  if (!(s.frequency > 0) || !(s.cycles > 0) || !(s.dt > 0) || s.ramp_cycles < 0 ||
      2 * s.ramp_cycles > s.cycles) {
    throw input_error("ramped sine needs frequency, cycles, dt > 0 and 0 ≤ 2·ramp_cycles ≤ cycles",
                      {.key = "motion",
                       .value = fmt::format("f={} N={} ramp={} dt={}", s.frequency, s.cycles,
                                            s.ramp_cycles, s.dt)});
  }
  const double total = s.cycles / s.frequency;
  const double ramp = s.ramp_cycles / s.frequency;
  const auto n = static_cast<std::size_t>(std::llround(total / s.dt));
  TimeSeries out;
  out.time.resize(n + 1);
  out.value.resize(n + 1);
  for (std::size_t i = 0; i <= n; ++i) {
    const double t = total * static_cast<double>(i) / static_cast<double>(n);
    const double envelope = ramp > 0 ? std::clamp(std::min(t, total - t) / ramp, 0.0, 1.0) : 1.0;
    out.time[i] = t;
    out.value[i] = s.amplitude * envelope * std::sin(2.0 * std::numbers::pi * s.frequency * t);
  }
  return out;
}

TimeSeries read_motion_csv(const std::filesystem::path& path, const std::string& key,
                           double value_scale) {
  std::ifstream in(path);
  if (!in)
    throw input_error(fmt::format("cannot read motion file {}", path.string()),
                      {.key = key, .value = path.string()});
  std::string line;
  std::getline(in, line);
  TimeSeries out;
  int row = 1;
  while (std::getline(in, line)) {
    ++row;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream fields(line);
    double t = 0, v = 0;
    if (!(fields >> t >> v)) {
      throw input_error(
          fmt::format("motion file {} row {} is not 'time, value'", path.string(), row),
          {.file = path.string(), .line = row, .key = key, .value = line});
    }
    out.time.push_back(t);
    out.value.push_back(v * value_scale);
  }
  try {
    out.validate(key);
  } catch (const Error& e) {
    throw e.with_context({.file = path.string()});
  }
  return out;
}

TimeSeries resample(const TimeSeries& s, double dt) {
  TimeSeries out;
  if (s.time.empty()) return out;
  const double start = s.time.front(), end = s.time.back();
  const auto count = static_cast<std::size_t>(std::floor((end - start) / dt + 1e-9)) + 1;
  for (std::size_t i = 0; i < count; ++i) {
    const double t = start + static_cast<double>(i) * dt;
    out.time.push_back(t);
    out.value.push_back(s.at(t));
  }
  return out;
}

TimeSeries integrate(const TimeSeries& s) {
  TimeSeries out{s.time, std::vector<double>(s.value.size(), 0.0)};
  for (std::size_t i = 1; i < s.time.size(); ++i) {
    out.value[i] =
        out.value[i - 1] + 0.5 * (s.value[i] + s.value[i - 1]) * (s.time[i] - s.time[i - 1]);
  }
  return out;
}

TimeSeries baseline_correct(const TimeSeries& a) {
  // Velocity and displacement at the end are linear in (c₀, c₁); integrate the record and
  // the two basis functions with the same trapezoid rule so the correction is exact for it.
  auto end_values = [&](const std::vector<double>& values) {
    const TimeSeries v = integrate({a.time, values});
    const TimeSeries d = integrate(v);
    return std::array<double, 2>{v.value.back(), d.value.back()};
  };
  std::vector<double> one(a.time.size(), 1.0), ramp(a.time.size());
  for (std::size_t i = 0; i < a.time.size(); ++i) ramp[i] = a.time[i] - a.time.front();
  const std::array<double, 2> r = end_values(a.value);
  const std::array<double, 2> e0 = end_values(one);
  const std::array<double, 2> e1 = end_values(ramp);
  const double det = e0[0] * e1[1] - e1[0] * e0[1];
  const double c0 = (-r[0] * e1[1] + e1[0] * r[1]) / det;
  const double c1 = (-e0[0] * r[1] + r[0] * e0[1]) / det;
  TimeSeries out = a;
  for (std::size_t i = 0; i < a.time.size(); ++i) out.value[i] += c0 + c1 * ramp[i];
  return out;
}

namespace {
struct Biquad {
  double b0, b1, b2, a1, a2;
  void run(std::vector<double>& x) const {
    double x1 = 0, x2 = 0, y1 = 0, y2 = 0;
    for (double& v : x) {
      const double y = b0 * v + b1 * x1 + b2 * x2 - a1 * y1 - a2 * y2;
      x2 = x1;
      x1 = v;
      y2 = y1;
      y1 = y;
      v = y;
    }
  }
};
}  // namespace

TimeSeries low_pass(const TimeSeries& s, double cutoff_hz) {
  if (s.time.size() < 3) return s;
  const double dt = (s.time.back() - s.time.front()) / static_cast<double>(s.time.size() - 1);
  if (!(cutoff_hz > 0) || cutoff_hz >= 0.5 / dt) {
    throw input_error("low-pass cutoff must be positive and below the Nyquist frequency",
                      {.key = "motion.low_pass_hz",
                       .value = fmt::format("{}", cutoff_hz),
                       .allowed = fmt::format("(0, {})", 0.5 / dt)});
  }
  // Bilinear transform of the 4th-order Butterworth as two biquads (pole Qs 0.5412, 1.3066).
  const double k = std::tan(std::numbers::pi * cutoff_hz * dt);
  std::vector<Biquad> sections;
  for (double q : {0.54119610014619690, 1.3065629648763766}) {
    const double norm = 1.0 / (1.0 + k / q + k * k);
    sections.push_back({k * k * norm, 2 * k * k * norm, k * k * norm, 2 * (k * k - 1) * norm,
                        (1 - k / q + k * k) * norm});
  }
  TimeSeries out = s;
  for (const Biquad& b : sections) b.run(out.value);
  std::reverse(out.value.begin(), out.value.end());
  for (const Biquad& b : sections) b.run(out.value);
  std::reverse(out.value.begin(), out.value.end());
  return out;
}

std::vector<double> response_spectrum(const TimeSeries& a, const std::vector<double>& periods,
                                      double xi) {
  std::vector<double> out;
  out.reserve(periods.size());
  for (double period : periods) {
    const double w = 2.0 * std::numbers::pi / period;
    const double wd = w * std::sqrt(1.0 - xi * xi);
    double x = 0.0, v = 0.0, peak = 0.0;
    for (std::size_t i = 1; i < a.time.size(); ++i) {
      const double dt = a.time[i] - a.time[i - 1];
      // Nigam & Jennings (1969): exact step of ẍ + 2ξωẋ + ω²x = −a(t) with a linear in the step.
      const double e = std::exp(-xi * w * dt), s = std::sin(wd * dt), c = std::cos(wd * dt);
      const double r = xi / std::sqrt(1 - xi * xi);
      const double a11 = e * (r * s + c), a12 = e * s / wd;
      const double a21 = -w / std::sqrt(1 - xi * xi) * e * s, a22 = e * (c - r * s);
      const double t1 = (2 * xi * xi - 1) / (w * w * dt), t2 = 2 * xi / (w * w * w * dt);
      const double b11 = e * ((t1 + xi / w) * s / wd + (t2 + 1 / (w * w)) * c) - t2;
      const double b12 = -e * (t1 * s / wd + t2 * c) - 1 / (w * w) + t2;
      const double b21 =
          e * ((t1 + xi / w) * (c - r * s) - (t2 + 1 / (w * w)) * (wd * s + xi * w * c)) +
          1 / (w * w * dt);
      const double b22 = -e * (t1 * (c - r * s) - t2 * (wd * s + xi * w * c)) - 1 / (w * w * dt);
      const double xn = a11 * x + a12 * v + b11 * a.value[i - 1] + b12 * a.value[i];
      const double vn = a21 * x + a22 * v + b21 * a.value[i - 1] + b22 * a.value[i];
      x = xn;
      v = vn;
      peak = std::max(peak, std::abs(x));
    }
    out.push_back(w * w * peak);
  }
  return out;
}

}  // namespace liquefy::continuum
