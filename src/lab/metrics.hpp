#pragma once
// Cycle metrics of one stage, as docs/lab.md (L6)–(L11) defines them, accumulated
// step by step so they apply equally to a driver run and to a synthetic signal in a test.
//
// Definitions (also in docs/lab.md):
//  - a half-cycle is the path between two consecutive reversals (the first one starts at the
//    stage start, the last one ends at the stage end); N = completed half-cycles / 2;
//  - the amplitude of a half-cycle is max |strain| in it, the driving strain measured from the
//    stage start (γ_xz for simple shear and torsion: γ_SA; ε_zz for triaxial: ε_a,SA);
//  - N to an amplitude criterion (1, 3, 5 %) is N at the first step where |strain| reaches it,
//    i.e. the half-cycles completed before the one in which it happens, over two;
//  - the double amplitude of a cycle is max − min of the strain over its two half-cycles;
//  - initial liquefaction is the first step with r_u ≥ ru_threshold or p ≤ p_ratio · p0, or
//    p at the material's low-stress cut-off p_min (its p = 0: below it p is never reached);
//  - γ_sf of a half-cycle is Σ |Δγ| over its steps that end with p < p_th;
//  - N to a double-amplitude criterion is N at the first step where the peak-to-peak strain
//    over the running half-cycle and the one before it (one cycle, sliding by half-cycles)
//    reaches it;
//  - N to a γ_sf criterion is N at the first step where the running half-cycle's γ_sf reaches
//    it;
//  - a criterion not reached is std::nullopt, written as null, never a number.

#include <optional>
#include <string>
#include <vector>

namespace liquefy::lab {

struct MetricsOptions {
  double ru_threshold = 0.98;
  double p_ratio_threshold = 0.01;  ///< initial liquefaction also when p ≤ this · p0
  /// The material's smallest p [Pa] (SANISAND's cut-off ε_m p_at; 0: none): a p held there
  /// is initial liquefaction too, since a cut-off above p_ratio · p0 makes that unreachable.
  double p_floor = 0.0;
  double p_th = 10e3;  ///< semifluidized threshold [Pa] for γ_sf
  std::vector<double> amplitude_criteria{0.01, 0.03, 0.05};
  std::vector<double> double_amplitude_criteria{0.01, 0.03, 0.05, 0.075};
  std::vector<double> gamma_sf_criteria{};  ///< none unless the stage asks
};

/// One step as the metrics see it.
struct MetricSample {
  long step = 0;
  double strain = 0.0;  ///< driving strain from the stage start (γ_xz or ε_zz)
  double gamma = 0.0;   ///< shear strain from the stage start used for γ_sf
  double p = 0.0;       ///< mean effective stress [Pa]
  double ru = 0.0;
  double l = 0.0;
};

/// The first step of a stage in which the strain liquefaction factor l grew (SANISAND-Sf's
/// first semifluidized entry) and the p_cyc = (p_in/p_inr)^a it grew with. p_in starts at the
/// initial p0, so a sample that reaches p_th within its first half-cycles grows l with
/// p_cyc = (p0/p_inr)^a, which can be orders of magnitude above its value after later
/// reversals (l then saturates within a few steps). The source's rule, kept, and reported.
struct SemifluidizedEntry {
  long step = 0;
  double cycle = 0.0;
  double p_in = 0.0;  ///< [Pa]
  double p0 = 0.0;    ///< the test's initial mean effective stress [Pa]
  double p_cyc = 1.0;
  /// p_in is still about the initial p0 (≥ 0.9 p0): no reversal has lowered it yet.
  bool p_in_near_p0 = false;
};

struct StageMetrics {
  MetricsOptions options;  ///< the criteria the cycles_to_* entries belong to
  std::vector<long> reversal_steps;
  std::vector<double> amplitude_per_half_cycle;  ///< γ_SA or ε_a,SA
  std::vector<double> gamma_sf_per_half_cycle;
  std::vector<double> double_amplitude_per_cycle;  ///< complete cycles only
  std::vector<double> min_strain_per_half_cycle;   ///< driving strain from the stage start
  std::vector<double> max_strain_per_half_cycle;
  std::vector<double> l_per_half_cycle;  ///< largest l reached in each half-cycle
  std::vector<double> max_ru_per_half_cycle;
  int half_cycles = 0;  ///< completed (reversals)
  std::optional<double> cycles_to_liquefaction;
  std::optional<long> liquefaction_step;
  std::vector<std::optional<double>> cycles_to_amplitude;  ///< per MetricsOptions criterion
  std::vector<std::optional<double>> cycles_to_double_amplitude;
  std::vector<std::optional<double>> cycles_to_gamma_sf;
  /// Half-cycle (0-based) in which a stop criterion was met; the stage may end later, at the
  /// reversal that closes it (stop.at_half_cycle_end).
  std::optional<int> stop_half_cycle;
  std::optional<SemifluidizedEntry> first_semifluidized;
  double final_l = 0.0;
  double final_ru = 0.0;
  double max_ru = 0.0;
  double min_p = 0.0;  ///< [Pa]
  double max_abs_strain = 0.0;
  long steps = 0;
  std::string end_reason;  ///< "target", "max_cycles", "stop.gamma_sa", "steps", "cancelled", ...
};

class CycleMetrics {
 public:
  CycleMetrics(MetricsOptions options, double p0);
  /// Feeds the state at the end of a step (the stage's start state is not a step).
  void add(const MetricSample& sample);
  /// The step fed last was a reversal: its half-cycle ends there.
  void reversal();
  /// A stop criterion was met in the running half-cycle (recorded once).
  void mark_stop();
  /// l grew in the step fed last (the first call is kept).
  void semifluidized_entry(const SemifluidizedEntry& entry);
  /// Peak-to-peak strain over the running half-cycle and the one before it.
  double running_double_amplitude() const;
  int half_cycles() const { return completed_half_cycles_; }
  double cycles() const { return 0.5 * completed_half_cycles_; }
  /// Closes the running half-cycle (if it has steps) and returns the metrics.
  StageMetrics finish(std::string end_reason);
  const MetricsOptions& options() const { return options_; }

 private:
  void close_half_cycle();

  MetricsOptions options_;
  double p0_;
  StageMetrics metrics_;
  int completed_half_cycles_ = 0;
  bool half_open_ = false;  ///< the running half-cycle has at least one step
  double half_max_abs_ = 0.0;
  double half_min_ = 0.0;
  double half_max_ = 0.0;
  double half_gamma_sf_ = 0.0;
  double half_max_l_ = 0.0;
  double half_max_ru_ = 0.0;
  double previous_half_min_ = 0.0;
  double previous_half_max_ = 0.0;
  bool has_previous_half_ = false;
  double previous_gamma_ = 0.0;
  bool any_sample_ = false;
  long last_step_ = 0;
};

}  // namespace liquefy::lab
