#pragma once
// The calibration loop: a derivative-free bounded search (NLopt's BOBYQA, or Nelder–Mead) over
// the normalised parameters, every evaluation appended to evaluations.csv as it completes (so a
// run interrupted by Ctrl-C resumes where it stopped and reproduces the same result: the
// optimizer is deterministic and asks for the same points, which are answered from the file),
// then the sensitivity of the targets to the parameters at the optimum, and the outputs:
// calibration.json (fit per target, sensitivity, correlation), fit.csv, the fitted [material]
// fragment and a named preset file. docs/calibrate.md.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "calibrate/evaluation.hpp"
#include "calibrate/spec.hpp"

namespace liquefy::calibrate {

struct CalibrationOptions {
  std::filesystem::path out_dir;
  bool quiet = false;
};

/// Finite-difference sensitivity at the optimum (central where the bounds allow).
struct Sensitivity {
  std::vector<std::vector<double>> derivatives;   ///< [residual member][parameter] d value / d θ
  std::vector<std::vector<double>> elasticities;  ///< d ln value / d ln θ (NaN where undefined)
  std::vector<double> standard_errors;  ///< of θ, with the tolerances as 1σ of the targets
  std::vector<std::vector<double>> correlation;  ///< of the parameter estimates
  double condition = 0.0;                        ///< of Jᵀ W J (in u)
  bool identifiable = true;                      ///< Jᵀ W J is well conditioned
};

struct CalibrationResult {
  Evaluation start;
  Evaluation best;
  int evaluations = 0;  ///< asked by the optimizer (cached ones included)
  int cached = 0;       ///< answered from an earlier run's evaluations.csv
  std::string termination;
  bool cancelled = false;
  std::optional<Sensitivity> sensitivity;
};

/// Runs the calibration, writing every output into options.out_dir (which must exist).
CalibrationResult run_calibration(const Spec& spec, const CalibrationOptions& options);

}  // namespace liquefy::calibrate
