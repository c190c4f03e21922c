#pragma once
// The objective of a calibration: for a parameter set, run every target's lab cases (in
// parallel, each run independent and deterministic, so the result does not depend on the
// number of threads or the order of the runs), extract each target's metric or curve, and
// sum the weighted squared residuals.
//
//   residual of a metric member  r = (model − target) / tolerance
//   residual of a curve point    r_k = sqrt(w_k) d_k / tolerance   (d_k in scaled units)
//   objective                    Σ_metric targets w Σ_members r² + Σ_curve targets w Σ_k r_k² / Σ_k
//   w_k

#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "calibrate/spec.hpp"
#include "lab/metrics.hpp"

namespace liquefy::calibrate {

/// What one lab run gave: its stage metrics, every scalar quantity, and the results columns
/// some curve target asked for (all steps, with their stage).
struct RunResult {
  std::vector<lab::StageMetrics> stages;
  std::vector<int> max_cycles;  ///< per stage, for "not reached within N cycles"
  std::map<std::string, double> quantities;
  std::map<std::string, std::vector<double>> columns;
  std::vector<int> row_stage;
  std::string error;  ///< the run failed (numerical error): the members get the penalty
  bool cancelled = false;
  double seconds = 0.0;
};

/// A member's metric: the lab's own value (half-cycle resolution, as metrics.json gives it),
/// the interpolated one the objective uses when the target is smooth, and its residual(s).
struct MemberResult {
  std::optional<double> value;   ///< lab definition; empty when not reached
  std::optional<double> smooth;  ///< interpolated between half-cycles
  double used = kNaN;            ///< what entered the residual (capped value when not reached)
  bool reached = false;
  std::vector<double> residuals;
  std::string note;  ///< "not reached within 40 cycles", the run's error, ...
};

struct Evaluation {
  std::vector<double> values;  ///< parameter values, in Spec::parameters order
  double objective = 0.0;
  std::vector<std::vector<MemberResult>> targets;  ///< [target][member]
  /// The runs behind each member, kept on request (figures of the start and the optimum).
  std::vector<std::vector<std::shared_ptr<const RunResult>>> runs;
  bool failed = false;     ///< some run failed (its members carry the penalty)
  bool cancelled = false;  ///< interrupted: the objective is not valid
  double seconds = 0.0;    ///< CPU-time proxy: the sum of the runs' wall times
};

class Evaluator {
 public:
  Evaluator(const Spec& spec, unsigned threads);

  /// Evaluates each parameter set; all their runs share one pool of threads.
  std::vector<Evaluation> evaluate(const std::vector<std::vector<double>>& parameter_sets,
                                   bool keep_runs = false);
  unsigned threads() const { return threads_; }
  /// Distinct lab runs per evaluation (targets sharing a run are run once).
  std::size_t runs_per_evaluation() const { return plans_.size(); }

 private:
  /// A distinct run of one evaluation: which target case, its non-parameter overrides, and
  /// what the targets using it need recorded.
  struct RunPlan {
    std::size_t target = 0;  ///< the first target using it (its case text)
    std::vector<std::string> overrides;
    std::set<int> finish_half_cycle;  ///< stages run to the end of their stop's half-cycle
    std::vector<std::string> columns;
    std::map<int, std::vector<double>> amplitude, double_amplitude, gamma_sf;  ///< per stage
  };
  RunResult run(const RunPlan& plan, const std::vector<double>& values) const;
  void score(Evaluation& evaluation,
             const std::vector<std::shared_ptr<const RunResult>>& runs) const;

  const Spec& spec_;
  unsigned threads_;
  std::vector<RunPlan> plans_;
  std::vector<std::vector<std::size_t>> plan_of_;  ///< [target][member] → plan index
  std::vector<double> last_seconds_;               ///< per plan, for longest-first order
};

/// The metric of one target member from its run (exposed for tests).
MemberResult member_result(const Target& target, std::size_t member, const RunResult& run,
                           double missing_penalty);

}  // namespace liquefy::calibrate
