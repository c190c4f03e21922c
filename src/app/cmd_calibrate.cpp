// `liquefy calibrate CASE.toml`: fit lab-case parameters to targets (docs/calibrate.md).
#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "app/command.hpp"
#include "calibrate/calibration.hpp"
#include "calibrate/spec.hpp"

namespace {

using namespace liquefy;

/// Quantities for [[check]]: parameter.<key> (the fitted value), objective, objective_start,
/// objective_ratio (optimum / start), evaluations, target.T.M.value (what entered the residual) and
/// target.T.M.relative_error, parameter.<key>.standard_error.
void add_quantities(const calibrate::Spec& spec, const calibrate::CalibrationResult& result,
                    std::map<std::string, double>& q) {
  q["evaluations"] = result.evaluations;
  if (result.best.values.empty()) return;
  q["objective"] = result.best.objective;
  q["objective_start"] = result.start.objective;
  if (result.start.objective > 0.0)
    q["objective_ratio"] = result.best.objective / result.start.objective;
  for (std::size_t i = 0; i < spec.parameters.size(); ++i) {
    const std::string key = "parameter." + spec.parameters[i].key;
    q[key] = result.best.values[i];
    if (result.sensitivity && std::isfinite(result.sensitivity->standard_errors[i])) {
      q[key + ".standard_error"] = result.sensitivity->standard_errors[i];
    }
  }
  for (std::size_t t = 0; t < spec.targets.size(); ++t) {
    for (std::size_t m = 0; m < spec.targets[t].members.size(); ++m) {
      const auto& member = result.best.targets[t][m];
      if (!member.reached) continue;
      const std::string prefix = fmt::format("target.{}.{}.", t, m);
      q[prefix + "value"] = member.used;
      const double goal = spec.targets[t].members[m].target;
      if (std::isfinite(goal) && goal != 0.0)
        q[prefix + "relative_error"] = (member.used - goal) / goal;
    }
  }
}

void run_calibrate(app::RunContext& ctx) {
  const calibrate::Spec spec = calibrate::read_spec(ctx.case_file);
  const calibrate::CalibrationResult result =
      calibrate::run_calibration(spec, {.out_dir = ctx.out_dir, .quiet = ctx.quiet});
  add_quantities(spec, result, ctx.quantities);
  nlohmann::json summary;
  summary["termination"] = result.termination;
  summary["evaluations"] = result.evaluations;
  summary["cached_evaluations"] = result.cached;
  if (!result.best.values.empty()) {
    summary["objective"] = result.best.objective;
    nlohmann::json best = nlohmann::json::object();
    for (std::size_t i = 0; i < spec.parameters.size(); ++i)
      best[spec.parameters[i].key] = result.best.values[i];
    summary["best"] = best;
  }
  summary["files"] = {"evaluations.csv", "calibration.json", "fit.csv", "material.toml",
                      spec.settings.preset_name + ".preset.toml"};
  ctx.manifest.result_type = "calibration";
  ctx.manifest.extra_json = summary.dump();
}

app::CaseCommand calibrate_command() {
  app::CaseCommand command{
      "calibrate",
      "Fit material, integration or initial-state keys of lab cases to targets (NLopt)",
      "calibration", run_calibrate};
  // `liquefy calibrate CASE --out DIR` again resumes from DIR/evaluations.csv.
  command.resumes_in_out_dir = true;
  return command;
}

const app::Registrar registrar{calibrate_command()};

}  // namespace
