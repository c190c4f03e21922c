#pragma once
// Runs the stages of a read case (case_reader.hpp) on a model built from it: each stage's
// setup (boundary conditions, loads, properties, fluid, model switches), static equilibrium
// or dynamic stepping with the recorders, VTK snapshots and checkpoints, restart from a
// checkpoint, and the statistics and spectra at the end.

#include <filesystem>
#include <functional>
#include <map>
#include <string>

#include "continuum/case_reader.hpp"
#include "continuum/model.hpp"

namespace liquefy::continuum {

struct StageRunResult {
  /// Scalar results for [[check]] entries (see docs/continuum.md, "Quantities").
  std::map<std::string, double> quantities;
  bool interrupted = false;
};

/// How a run reports while it goes (a study runs several at once).
struct RunHooks {
  std::string log_prefix;    ///< put before every printed line, e.g. "[reference] "
  bool progress_bar = true;  ///< the per-stage progress line with ETA (unless quiet)
  /// Called after every dynamic step with the fraction of the case's dynamic time done.
  std::function<void(double)> on_progress;
};

/// The model of a case before its first stage: grid, solver options, gravity, the assigned
/// materials with their densities and permeabilities, fluid options.
Model build_model(const CaseConfig& config);

/// Runs every stage of `config` into `out_dir` (history.csv, motion_<name>.csv, spectra.csv,
/// grid.pvd + .vtu, checkpoints). A material failure stops the run with zone, stage, time and
/// state after finalizing the outputs.
StageRunResult run_stages(const CaseConfig& config, const std::filesystem::path& out_dir,
                          bool quiet, const RunHooks& hooks = {});

}  // namespace liquefy::continuum
