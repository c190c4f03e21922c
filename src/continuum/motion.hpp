#pragma once
// Input motions and response spectra.
//
// Synthesized motion (documented default envelope, "ramped sine"):
//   a(t) = A · e(t) · sin(2π f t),  0 ≤ t ≤ T = N / f,
//   e(t) = min(1, t / T_r, (T − t) / T_r),  T_r = ramp_cycles / f,
// a linear ramp up over the first `ramp_cycles` cycles and down over the last ones.
// Processing: low-pass (Butterworth, zero phase) then baseline correction: a correction
// a_c(t) = c₀ + c₁ t (least change in shape) chosen so that velocity and displacement at the
// end of the record are zero.
// Response spectra: pseudo-acceleration S_a = ω² max|x| of a damped SDOF oscillator under
// the base acceleration, integrated exactly for piecewise-linear excitation
// (Nigam & Jennings 1969).

#include <filesystem>
#include <string>
#include <vector>

namespace liquefy::continuum {

/// A sampled history (strictly increasing times). Values beyond the ends hold the end values.
struct TimeSeries {
  std::vector<double> time;
  std::vector<double> value;
  double at(double t) const;
  double duration() const { return time.empty() ? 0.0 : time.back() - time.front(); }
  /// Throws an input error naming `key` when times are not strictly increasing.
  void validate(const std::string& key) const;
};

struct RampedSine {
  double amplitude = 1.0;  ///< A, in the units of the result (m/s² for accelerations)
  double frequency = 1.0;  ///< f [Hz]
  double cycles = 16.0;    ///< N
  double ramp_cycles = 4.0;
  double dt = 0.001;
};
TimeSeries ramped_sine(const RampedSine& spec);

/// Reads a two-column CSV (time, value) with one header line; `value_scale` converts units
/// (e.g. 9.81 for a record in g). Non-monotonic time → input error naming `key` and the row.
TimeSeries read_motion_csv(const std::filesystem::path& path, const std::string& key,
                           double value_scale = 1.0);

/// The series at t₀, t₀ + dt, … (linear interpolation), up to its last time.
TimeSeries resample(const TimeSeries& series, double dt);
/// Cumulative trapezoidal integral, starting at 0.
TimeSeries integrate(const TimeSeries& series);
/// Adds c₀ + c₁ t so that the integrated velocity and displacement end at zero.
TimeSeries baseline_correct(const TimeSeries& acceleration);
/// 4th-order Butterworth low-pass applied forward and backward (zero phase); needs uniform dt.
TimeSeries low_pass(const TimeSeries& series, double cutoff_hz);

/// 5 %-damped (or `damping`) pseudo-acceleration spectrum at the given periods [s].
std::vector<double> response_spectrum(const TimeSeries& acceleration,
                                      const std::vector<double>& periods, double damping = 0.05);

}  // namespace liquefy::continuum
