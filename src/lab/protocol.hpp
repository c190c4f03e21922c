#pragma once
// A laboratory test as data (docs/lab.md, "Stages"): an initial state and a sequence of
// stages, each a standard test with its controls, reversal rule and stop criteria. The state
// is carried from stage to stage. Parsed from TOML by lab/case.hpp; built directly in tests.

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "lab/control.hpp"
#include "lab/history.hpp"
#include "lab/metrics.hpp"
#include "material/material.hpp"

namespace liquefy::lab {

enum class StageType : std::uint8_t {
  triaxial,
  simple_shear,
  torsional,
  reconsolidation,
  general,
  history
};
enum class Drainage : std::uint8_t { drained, undrained };

const char* to_string(StageType type);

/// Optional early ends of a stage; each is checked after every step.
struct StopCriteria {
  std::optional<double> gamma_sa;      ///< |driving strain| ≥ value (γ_xz, or ε_a for triaxial)
  std::optional<double> ru;            ///< r_u ≥ value
  std::optional<double> l;             ///< liquefaction factor ≥ value
  std::optional<double> axial_strain;  ///< |Δε_zz| ≥ value
  std::optional<double> gamma_da;      ///< double amplitude over one cycle ≥ value
  /// Cyclic stages: a criterion met ends the stage at the reversal that closes the running
  /// half-cycle (so that half-cycle's metrics are complete), not at once.
  bool at_half_cycle_end = false;
};

struct Stage {
  StageType type = StageType::triaxial;
  Drainage drainage = Drainage::drained;
  /// Magnitude of the driving strain per step: Δε_zz (triaxial) or Δγ_xz (shear).
  double strain_increment = 1e-5;
  /// First loading direction: triaxial extension (ε_zz decreasing) or negative γ_xz.
  bool negative_first = false;

  // Monotonic end (from the stage start): driving-strain target or (triaxial) a q level.
  std::optional<double> target_strain;
  std::optional<double> target_q;  ///< [Pa]

  // Cyclic reversals on the controlled stress (q for triaxial, τ_xz for shear) [Pa]:
  // the loading direction flips when it reaches reverse_high going up or reverse_low going
  // down. For shear, `csr` sets ±csr·σ'_v0 (simple shear) or ±csr·p'_0 (torsional) at the
  // stage start instead.
  std::optional<double> reverse_high;
  std::optional<double> reverse_low;
  std::optional<double> csr;
  /// Reversal on the driving strain at ±amplitude about the stage start instead.
  std::optional<double> strain_amplitude;
  int max_cycles = 40;
  /// A reversal level is declared unreachable when |driving strain| exceeds this.
  double max_strain = 0.5;
  long max_steps = 20'000'000;

  StopCriteria stop;

  // Reconsolidation: σ'_zz to target_sigma_v and τ_xz to zero with lateral strains fixed,
  // in steps of at most stress_increment.
  double target_sigma_v = 0.0;      ///< [Pa]
  double stress_increment = 500.0;  ///< [Pa]

  // General stage: the six per-step conditions, run for `steps` steps.
  std::vector<Condition> conditions;
  long steps = 0;

  // History stage: the table's columns are followed, changes from its first row imposed from
  // the stage start, linearly interpolated over max(substeps, ⌈Δt / time_increment⌉) steps per
  // row interval; `conditions` hold the components the table leaves out (targets zero:
  // held strain or stress) and the constraints (constant volume, equal lateral strains).
  std::shared_ptr<const HistoryTable> history;
  long substeps = 1;
  std::optional<double> time_increment;

  MetricsOptions metrics;
  /// Dotted prefix for messages ("stage.1").
  std::string key;

  bool cyclic() const { return reverse_high || reverse_low || csr || strain_amplitude; }
};

struct LabTest {
  material::MaterialModel model;
  Sym3 initial_stress = Sym3::Zero();  ///< effective, compression positive [Pa]
  double initial_void_ratio = 0.7;
  std::vector<Stage> stages;
  material::IntegrationOptions integration;
  SolverOptions solver;
};

/// Everything a recorder can want from one step (state at the end of the step).
struct StepRecord {
  long step = 0;  ///< 0 is the initial state
  int stage = 0;
  double cycle = 0.0;              ///< completed half-cycles / 2 in the stage
  Voigt6 strain = Voigt6::Zero();  ///< total engineering strain from the test start
  Voigt6 stress = Voigt6::Zero();  ///< effective stress [Pa]
  double void_ratio = 0.0;
  double psi = 0.0;  ///< state parameter (NaN when the model has none)
  double ru = 0.0;
  double l = 0.0;
  int substeps = 0;
  int iterations = 0;
  bool reversal = false;
  bool unreliable = false;
};

struct RunHooks {
  std::function<void(const StepRecord&)> on_step;
  /// Fraction of the whole test done, in [0, 1]; called every few hundred steps.
  std::function<void(double)> on_progress;
  /// Polled between steps; true ends the run cleanly (result.cancelled).
  std::function<bool()> cancelled;
  /// Called with the metrics of each stage as it ends.
  std::function<void(const StageMetrics&)> on_stage;
};

struct TestResult {
  std::vector<StageMetrics> stages;
  material::MaterialState final_state;
  long steps = 0;
  long unreliable_steps = 0;
  long loose_steps = 0;           ///< steps accepted within the loose tolerance only
  long split_steps = 0;           ///< steps solved as halves (see the driver)
  double largest_residual = 0.0;  ///< largest stress-condition violation accepted [Pa]
  bool cancelled = false;
};

/// Runs the test. A step the controls cannot satisfy, a failed material update, or a reversal
/// level the material cannot reach throw (numerical or input errors naming the stage, step
/// and state) after on_step has seen every accepted step, so recorders keep valid output.
TestResult run_test(const LabTest& test, const RunHooks& hooks);

/// Strain liquefaction factor l of a state (0 for models without one) and state parameter ψ
/// (NaN for models without a critical state).
double liquefaction_factor(const material::MaterialState& state);
double state_parameter(const material::MaterialModel& model, const material::MaterialState& state);

}  // namespace liquefy::lab
