#pragma once
// A calibration case (`liquefy calibrate CASE.toml`, keys in docs/calibrate.md): the
// parameters to fit (any numeric key of a lab case, with bounds), the targets to fit them to
// (lab cases and what to match: a cycle metric, any run quantity, or a curve from a CSV of
// laboratory data; a target may be a sweep, e.g. a CSR–N curve) and the optimizer's settings.
// read_spec validates everything up front, so bad input is an input error naming the key
// before the first evaluation.

#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "io/case_file.hpp"

namespace liquefy::calibrate {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// One fitted value. The optimizer works on u ∈ [0, 1] per parameter: value = min + u (max −
/// min), or on a log scale value = min (max/min)^u, so parameters of different units and
/// magnitudes take comparable steps.
struct Parameter {
  std::string key;  ///< dotted key of the target lab cases, e.g. "material.x"
  double min = 0.0;
  double max = 1.0;
  double start = 0.5;
  bool log = false;

  double to_value(double u) const;
  double to_unit(double value) const;
};

enum class Metric : std::uint8_t {
  cycles_to_amplitude,             ///< N to γ_SA (ε_a,SA) = level
  cycles_to_double_amplitude,      ///< N to γ_DA = level
  cycles_to_initial_liquefaction,  ///< N to r_u ≥ r_u_threshold (or p ≤ p-ratio p0)
  cycles_to_l,                     ///< N to l = level
  gamma_sf_at_l,                   ///< γ_sf of the half-cycle in which l first reaches level
  cycles_to_gamma_sf,              ///< N to a half-cycle γ_sf = level
  final_l,                         ///< l at the end of the stage
  quantity,                        ///< any run quantity ([[check]] names, metrics.json entries)
  curve,                           ///< a results column against laboratory data (CSV)
};

const char* to_string(Metric metric);

/// One run of a target and what it should give (metric targets).
struct Member {
  std::vector<std::string> overrides;  ///< the member's own `--set`s (its sweep values)
  std::string label;                   ///< "material.x=4" (empty for a single run)
  double sweep_value = kNaN;           ///< value of the first swept key (figures' abscissa)
  double target = kNaN;
};

/// A results column of the run against laboratory data (metric = "curve").
struct CurveData {
  std::string x, y;             ///< results.csv columns of the model
  std::vector<double> xs, ys;   ///< the data
  std::vector<double> weights;  ///< per point (1 when the file has no weight column)
  bool nearest = false;         ///< distance to the model's polyline instead of y at x
  double x_scale = 1.0, y_scale = 1.0;
  std::optional<int> stage;  ///< only this stage's steps
  std::filesystem::path file;
};

struct Target {
  std::string name;
  std::string key;        ///< "target.0", for messages
  std::string case_text;  ///< the lab case, TOML
  std::string case_name;  ///< file (or "<calibration file> [target.K.case]") for messages
  std::vector<std::string> overrides;  ///< the target's `set`
  Metric metric = Metric::cycles_to_amplitude;
  double level = kNaN;  ///< the metric's argument (amplitude, l, γ_sf)
  int stage = 0;
  bool last_stage = false;  ///< final_l without `stage`: the test's last stage
  std::string quantity;
  /// Cycle counts and γ_sf(l) interpolated between half-cycles, so the objective is
  /// continuous in the parameters (the report also gives the lab's half-cycle values).
  bool smooth = true;
  std::optional<double> tolerance;  ///< absolute, in the metric's unit
  double rel_tolerance = 0.1;       ///< of |target| when no absolute tolerance is given
  double weight = 1.0;
  std::string sweep_key;  ///< the first swept key (figures)
  std::vector<Member> members;
  std::optional<CurveData> curve;

  /// The residual scale of a member: the absolute tolerance, else rel_tolerance |target|.
  double tolerance_for(double target) const;
};

enum class Algorithm : std::uint8_t { bobyqa, nelder_mead };

struct Settings {
  Algorithm algorithm = Algorithm::bobyqa;
  int max_evaluations = 100;
  double x_tolerance = 1e-3;          ///< on u: the search ends when a step moves every u less
  double objective_tolerance = 1e-4;  ///< relative change of the objective that ends the search
  double initial_step = 0.1;          ///< first steps in u
  unsigned threads = 0;               ///< 0: LIQUEFY_THREADS, else all cores
  std::string preset_name;            ///< preset file written with the result
  std::vector<std::string> lab_set;   ///< overrides applied to every target run
  bool sensitivity = true;
  double sensitivity_step = 0.05;  ///< in u, for the finite differences at the optimum
  double missing_penalty = 10.0;   ///< residual of a metric the run does not reach
};

struct Spec {
  Settings settings;
  std::vector<Parameter> parameters;
  std::vector<Target> targets;
  std::string title;
  std::filesystem::path case_file;
  /// Hash of everything that decides an evaluation's result (targets, lab overrides,
  /// parameter keys, penalty, the build): evaluations.csv of another fingerprint is not reused.
  std::string fingerprint;
};

/// Reads [calibration], [[parameter]], [[target]] from the case and finishes its root (the
/// runner has read `command`, [reduced] and [[check]] before).
/// Every target member is read once as a lab case with the start values, so a parameter key
/// no lab case accepts, or a bad target case, is an input error naming the key.
Spec read_spec(io::CaseFile& file);

/// `--set` text of a parameter value: round-trips exactly (%.17g).
std::string override_text(const std::string& key, double value);

}  // namespace liquefy::calibrate
