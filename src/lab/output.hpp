#pragma once
// The results contract of one lab run (docs/lab.md): results.csv (one row per recorded step),
// metrics.json (per-stage cycle metrics, null when a criterion was not reached) and the scalar
// quantities [[check]] entries refer to.

#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "io/csv.hpp"
#include "lab/case.hpp"

namespace liquefy::lab {

/// Columns of results.csv, in order, with their meaning (docs/results.md is generated from
/// these: `liquefy columns`).
const std::vector<io::ColumnDoc>& results_column_docs();
/// Column names of results.csv, in order (units in the names).
const std::vector<std::string>& results_columns();
/// Every scalar quantity a run of this case can report ("<n>" = any index), for checking
/// [[check]] quantities before the run.
std::vector<std::string> quantity_names(const LabCase& lab_case);
/// One results.csv row for a step record (same order as results_columns()).
std::vector<double> results_row(const StepRecord& record);

/// The steps results.csv keeps (`[output]`, OutputOptions): the events (step 0, reversals, the
/// step each stage's r_u first reaches its r_u_threshold, unreliable steps, each stage's last
/// step) and the steps the criteria select — every n-th step, or a strain or stress component
/// moved by the set change since the last row — handed to `write` in order. close() writes a
/// pending stage end.
class StepDecimator {
 public:
  StepDecimator(const LabCase& lab_case, std::function<void(const StepRecord&)> write);
  void record(const StepRecord& record);
  void close();

 private:
  bool keep(const StepRecord& record);
  void write(const StepRecord& record);

  OutputOptions options_;
  std::vector<double> ru_thresholds_;  ///< per stage
  std::function<void(const StepRecord&)> write_;
  std::optional<StepRecord> pending_;
  std::optional<StepRecord> last_written_;
  int liquefied_stage_ = -1;  ///< the last stage whose r_u reached its threshold
};

struct RunOutput {
  TestResult result;
  std::map<std::string, double> quantities;
  std::string metrics_json;  ///< the content of metrics.json
};

/// Runs the case, writing results.csv and metrics.json into `dir` (created). When the run
/// throws, both files are still finalized with every accepted step and the completed stages
/// (metrics.json then carries "error"), and the error is rethrown.
RunOutput run_case(const LabCase& lab_case, const std::filesystem::path& dir,
                   const RunHooks& hooks);
/// The same run without any file (the caller keeps the steps through hooks.on_step):
/// quantities and metrics_json as run_case computes them; iso_error.* quantities included.
RunOutput run_case_in_memory(const LabCase& lab_case, const RunHooks& hooks);

/// Scalar quantities of a finished test (names in docs/lab.md), e.g.
/// "stage.0.cycles_to_gamma_sa_3pct" (absent when not reached), "final.l", "stage.0.min_p_kpa".
void add_metric_quantities(const std::vector<StageMetrics>& stages,
                           std::map<std::string, double>& quantities);

}  // namespace liquefy::lab
