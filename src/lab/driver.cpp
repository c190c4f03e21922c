#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "lab/protocol.hpp"
#include "material/sanisand.hpp"

namespace liquefy::lab {
namespace {

constexpr int kXX = 0, kYY = 1, kZZ = 2, kXY = 3, kYZ = 4, kXZ = 5;
constexpr double kPa = 1e-3;  // Pa → kPa

/// The per-step conditions of a standard test, loading in the positive direction.
std::vector<Condition> standard_conditions(const Stage& stage) {
  const double d = stage.strain_increment;
  const bool undrained = stage.drainage == Drainage::undrained;
  switch (stage.type) {
    case StageType::triaxial:
      if (undrained) {
        return {equal_lateral_strain(),   constant_volume(),        strain_component(kZZ, d),
                strain_component(kXY, 0), strain_component(kYZ, 0), strain_component(kXZ, 0)};
      }
      return {stress_component(kXX, 0), stress_component(kYY, 0), strain_component(kZZ, d),
              strain_component(kXY, 0), strain_component(kYZ, 0), strain_component(kXZ, 0)};
    case StageType::simple_shear:
      // Constant height when undrained (all normal strains zero ⇒ constant volume); drained
      // simple shear keeps σ'_zz instead. Lateral strains are zero in both (K0 box).
      return {strain_component(kXX, 0),
              strain_component(kYY, 0),
              undrained ? strain_component(kZZ, 0) : stress_component(kZZ, 0),
              strain_component(kXY, 0),
              strain_component(kYZ, 0),
              strain_component(kXZ, d)};
    case StageType::torsional:
      if (undrained) {
        return {deviatoric_stress_held(kXX), deviatoric_stress_held(kYY), constant_volume(),
                strain_component(kXY, 0),    strain_component(kYZ, 0),    strain_component(kXZ, d)};
      }
      return {stress_component(kXX, 0), stress_component(kYY, 0), stress_component(kZZ, 0),
              strain_component(kXY, 0), strain_component(kYZ, 0), strain_component(kXZ, d)};
    case StageType::reconsolidation:
    case StageType::general:
    case StageType::history:
      break;
  }
  return stage.conditions;
}

/// Δu / reference of an undrained stage (docs/lab.md (L4)): total stress held in the
/// controlled direction, so Δu = −Δσ' there.
double pore_pressure_ratio(const Stage& stage, const Voigt6& start, const Voigt6& now) {
  if (stage.drainage != Drainage::undrained) return 0.0;
  const double p0 = start.head<3>().mean();
  switch (stage.type) {
    case StageType::triaxial:
      return (start(kXX) - now(kXX)) / p0;  // cell pressure constant
    case StageType::simple_shear:
      return (start(kZZ) - now(kZZ)) / start(kZZ);  // r_u = Δu / σ'_v0
    default:
      return (p0 - now.head<3>().mean()) / p0;
  }
}

std::string describe_state(const Voigt6& stress, double void_ratio) {
  return fmt::format(
      "σ' = [{:.4g}, {:.4g}, {:.4g}, {:.4g}, {:.4g}, {:.4g}] kPa, p' = {:.4g} kPa, "
      "e = {:.5f}",
      stress(0) * kPa, stress(1) * kPa, stress(2) * kPa, stress(3) * kPa, stress(4) * kPa,
      stress(5) * kPa, stress.head<3>().mean() * kPa, void_ratio);
}

class TestRunner {
 public:
  TestRunner(const LabTest& test, const RunHooks& hooks)
      : test_(test),
        hooks_(hooks),
        state_(material::initial_state(test.model, test.initial_stress, test.initial_void_ratio)) {
    initial_p_ = tensor::mean(material::stress(state_));
  }

  TestResult run() {
    emit(0, 0.0, 0, false, false);
    for (std::size_t k = 0; k < test_.stages.size() && !result_.cancelled; ++k) {
      stage_index_ = static_cast<int>(k);
      result_.stages.push_back(run_stage(test_.stages[k]));
      if (hooks_.on_stage) hooks_.on_stage(result_.stages.back());
      // Within a stage progress is reported every 256 steps; its end is reported always, so a
      // finished run reads 100 % (not the last sample's share).
      if (hooks_.on_progress && !result_.cancelled) {
        hooks_.on_progress(static_cast<double>(k + 1) / static_cast<double>(test_.stages.size()));
      }
    }
    result_.final_state = state_;
    result_.steps = step_;
    result_.split_steps = split_steps_;
    return result_;
  }

 private:
  Voigt6 current_stress() const { return tensor::to_voigt_stress(material::stress(state_)); }

  void emit(int substeps, double cycle, int iterations, bool reversal, bool unreliable) {
    if (!hooks_.on_step) return;
    StepRecord record;
    record.step = step_;
    record.stage = stage_index_;
    record.cycle = cycle;
    record.strain = strain_;
    record.stress = current_stress();
    record.void_ratio = material::void_ratio(state_);
    record.psi = state_parameter(test_.model, state_);
    record.ru = ru_;
    record.l = liquefaction_factor(state_);
    record.substeps = substeps;
    record.iterations = iterations;
    record.reversal = reversal;
    record.unreliable = unreliable;
    hooks_.on_step(record);
  }

  [[noreturn]] void fail_step(const Stage& stage, const StepSolution& solution) const {
    throw Error(
        ErrorKind::numerical,
        fmt::format("{} ({}): step {} not solved: {}; largest stress-condition violation "
                    "{:.3g} Pa after {} material updates; state at the start of the step: {}",
                    stage.key, to_string(stage.type), step_ + 1, solution.failure,
                    solution.residual, solution.iterations,
                    describe_state(current_stress(), material::void_ratio(state_))),
        {.key = stage.key});
  }

  StepSolution solve(const Stage& stage, const StepControl& control, const Voigt6& guess) const {
    StepSolution solution = solve_from(state_, control, guess, 0);
    if (!solution.converged) fail_step(stage, solution);
    return solution;
  }

  /// A step the iteration cannot solve is split in two halves (recursively, up to 1/64): a
  /// model whose response is not smooth in Δε (coarse sub-stepping) is often smooth over
  /// the smaller increment. The halves are one recorded step.
  StepSolution solve_from(const material::MaterialState& start, const StepControl& control,
                          const Voigt6& guess, int depth) const {
    StepSolution whole =
        solve_step(test_.model, start, control, guess, test_.integration, test_.solver);
    if (whole.converged || depth >= 6) return whole;
    const StepControl half = control.scaled(0.5);
    StepSolution first = solve_from(start, half, 0.5 * guess, depth + 1);
    if (!first.converged) return first;
    StepSolution second = solve_from(first.state, half, first.strain_increment, depth + 1);
    if (!second.converged) return second;
    second.strain_increment += first.strain_increment;
    second.iterations += first.iterations + whole.iterations;
    second.info.substeps += first.info.substeps;
    second.loose = second.loose || first.loose;
    second.residual = std::max(first.residual, second.residual);
    ++split_steps_;
    return second;
  }

  /// Accepts a solved step, writes its results row and feeds the cycle metrics; returns the
  /// metric sample of the new state. Counters are read before `accept` consumes the solution.
  MetricSample record_step(StepSolution&& solution, const Stage& stage, const Voigt6& start_strain,
                           const Voigt6& start_stress, CycleMetrics& metrics, bool reversal) {
    const int substeps = solution.info.substeps;
    const int iterations = solution.iterations;
    const bool unreliable = solution.info.status == material::Status::unreliable;
    const double l_before = liquefaction_factor(state_);
    accept(std::move(solution));
    const MetricSample s = sample(stage, start_strain, start_stress);
    emit(substeps, metrics.cycles(), iterations, reversal, unreliable);
    metrics.add(s);
    if (s.l > l_before) note_semifluidized_entry(metrics);
    return s;
  }

  /// The first growth of l in a stage: which p_in (and so p_cyc) it grew with.
  void note_semifluidized_entry(CycleMetrics& metrics) const {
    const auto p_in = material::state_variable(state_, "p_in");
    if (!p_in) return;
    SemifluidizedEntry entry;
    entry.step = step_;
    entry.cycle = metrics.cycles();
    entry.p_in = *p_in;
    if (const auto* params = std::get_if<material::SanisandParams>(&test_.model)) {
      entry.p_cyc = material::cyclic_pressure_factor(*params, *p_in);
    }
    entry.p0 = initial_p_;
    entry.p_in_near_p0 = *p_in >= 0.9 * initial_p_;
    metrics.semifluidized_entry(entry);
  }

  void accept(StepSolution&& solution) {
    state_ = std::move(solution.state);
    strain_ += solution.strain_increment;
    ++step_;
    if (solution.info.status == material::Status::unreliable) ++result_.unreliable_steps;
    if (solution.loose) ++result_.loose_steps;
    result_.largest_residual = std::max(result_.largest_residual, solution.residual);
  }

  void report_progress(double stage_fraction) {
    if (!hooks_.on_progress || (step_ & 255) != 0) return;
    const double total = static_cast<double>(test_.stages.size());
    hooks_.on_progress(
        std::clamp((stage_index_ + std::clamp(stage_fraction, 0.0, 1.0)) / total, 0.0, 1.0));
  }

  bool cancelled() {
    if (hooks_.cancelled && hooks_.cancelled()) {
      result_.cancelled = true;
      return true;
    }
    return false;
  }

  MetricSample sample(const Stage& stage, const Voigt6& start_strain, const Voigt6& start_stress) {
    const Voigt6 stress = current_stress();
    ru_ = pore_pressure_ratio(stage, start_stress, stress);
    const Voigt6 relative = strain_ - start_strain;
    MetricSample s;
    s.step = step_;
    s.strain = driving_strain(stage, relative);
    s.gamma = stage.type == StageType::triaxial ? relative(kZZ) - relative(kXX) : relative(kXZ);
    s.p = stress.head<3>().mean();
    s.ru = ru_;
    s.l = liquefaction_factor(state_);
    return s;
  }

  static double driving_strain(const Stage& stage, const Voigt6& relative_strain) {
    return stage.type == StageType::triaxial ? relative_strain(kZZ) : relative_strain(kXZ);
  }
  static double controlled_stress(const Stage& stage, const Voigt6& stress) {
    return stage.type == StageType::triaxial ? stress(kZZ) - stress(kXX) : stress(kXZ);
  }

  StageMetrics run_stage(const Stage& stage) {
    if (stage.type == StageType::reconsolidation) return run_reconsolidation(stage);
    if (stage.type == StageType::general) return run_general(stage);
    if (stage.type == StageType::history) return run_history(stage);
    return run_standard(stage);
  }

  StageMetrics run_standard(const Stage& stage) {
    const Voigt6 start_strain = strain_;
    const Voigt6 start_stress = current_stress();
    const double p0 = start_stress.head<3>().mean();
    CycleMetrics metrics(stage.metrics, p0);
    ru_ = 0.0;

    std::optional<double> high = stage.reverse_high;
    std::optional<double> low = stage.reverse_low;
    if (stage.csr) {
      const double reference = stage.type == StageType::simple_shear ? start_stress(kZZ) : p0;
      high = *stage.csr * reference;
      low = -*stage.csr * reference;
    }
    const bool stress_reversal = high.has_value() || low.has_value();
    const StepControl base(standard_conditions(stage));
    double direction = stage.negative_first ? -1.0 : 1.0;
    Voigt6 guess = base.scaled(direction).direct_strain();
    if (!base.all_strain()) {
      guess = Voigt6::Zero();
      guess(stage.type == StageType::triaxial ? kZZ : kXZ) = direction * stage.strain_increment;
    }
    long stage_steps = 0;
    double progress = 0.0;  // monotone: the ETA must not jump back

    // Stress conditions of standard tests hold their stage-start values (nominal increments
    // are zero), aimed at absolutely so solver tolerances do not accumulate into drift.
    const std::vector<double> held = base.stress_values(start_stress);
    // Set when a stop criterion is met; with stop.at_half_cycle_end the stage goes on to the
    // reversal that closes the running half-cycle.
    std::string stop_reason;
    while (true) {
      if (cancelled()) return metrics.finish("cancelled");
      const StepControl control = base.all_strain()
                                      ? base.scaled(direction)
                                      : base.scaled(direction).aiming_at(held, current_stress());
      const double strain_before = driving_strain(stage, strain_ - start_strain);
      const double stress_before = controlled_stress(stage, current_stress());
      StepSolution solution = solve(stage, control, guess);
      const Voigt6 relative_after = strain_ + solution.strain_increment - start_strain;
      double strain_after = driving_strain(stage, relative_after);
      double stress_after =
          controlled_stress(stage, tensor::to_voigt_stress(material::stress(solution.state)));

      // Which event this step would overshoot, and the fraction of the step that lands on it.
      bool reversal = false;
      bool target_reached = false;
      double fraction = 1.0;
      auto land_on = [&](double before, double after, double level) {
        const double span = after - before;
        return span != 0.0 ? std::clamp((level - before) / span, 0.0, 1.0) : 1.0;
      };
      if (stress_reversal) {
        const std::optional<double>& level = direction > 0 ? high : low;
        if (level && direction * (stress_after - *level) >= 0.0) {
          reversal = true;
          fraction = land_on(stress_before, stress_after, *level);
        }
      } else if (stage.strain_amplitude) {
        const double level = direction * *stage.strain_amplitude;
        if (direction * (strain_after - level) >= 0.0) {
          reversal = true;
          fraction = land_on(strain_before, strain_after, level);
        }
      } else {
        if (stage.target_strain) {
          const double level = (stage.negative_first ? -1.0 : 1.0) * *stage.target_strain;
          if (direction * (strain_after - level) >= 0.0) {
            target_reached = true;
            fraction = land_on(strain_before, strain_after, level);
          }
        }
        if (stage.target_q && !target_reached) {
          const double level = *stage.target_q;
          const bool rising = level >= controlled_stress(stage, start_stress);
          if ((rising && stress_after >= level) || (!rising && stress_after <= level)) {
            target_reached = true;
            fraction = land_on(stress_before, stress_after, level);
          }
        }
      }
      if (fraction <= 1e-12) {
        fraction = 0.0;  // already on the level: the event happens without another step
      } else if (fraction < 1.0 - 1e-12) {
        solution = solve(stage, control.scaled(fraction), solution.strain_increment * fraction);
      }
      if (fraction > 0.0) {
        guess = solution.strain_increment / fraction;
        ++stage_steps;
        strain_after =
            record_step(std::move(solution), stage, start_strain, start_stress, metrics, reversal)
                .strain;
      }
      // The stop criterion sees the step before a reversal closes its half-cycle: a criterion
      // met on the reversal step belongs to the half-cycle that step ends (and γ_DA's window
      // still holds that half-cycle and the one before).
      const Voigt6 relative = strain_ - start_strain;
      const double magnitude = std::abs(driving_strain(stage, relative));
      if (stop_reason.empty() && !target_reached) {
        stop_reason = met_stop_criterion(stage, relative, magnitude, metrics);
        if (!stop_reason.empty()) {
          metrics.mark_stop();
          if (reversal) {
            metrics.reversal();
            return metrics.finish(stop_reason);
          }
          if (!(stage.stop.at_half_cycle_end && stage.cyclic())) return metrics.finish(stop_reason);
        }
      }
      if (reversal) {
        metrics.reversal();
        direction = -direction;
        guess = -guess;
        if (!stop_reason.empty()) return metrics.finish(stop_reason);
        if (metrics.half_cycles() >= 2 * stage.max_cycles) return metrics.finish("max_cycles");
      }
      if (target_reached) return metrics.finish("target");
      if (magnitude > stage.max_strain) {
        const std::string what =
            stress_reversal ? (stage.csr ? "csr" : "reversal level") : "target";
        throw input_error(
            fmt::format("{}: the material did not reach the {} in half-cycle {} before the "
                        "driving strain exceeded max_strain = {} (state: {}); lower the "
                        "amplitude or raise {}.max_strain",
                        stage.key, what, metrics.half_cycles() + 1, stage.max_strain,
                        describe_state(current_stress(), material::void_ratio(state_)), stage.key),
            {.key = stage.key + (stage.csr         ? ".csr"
                                 : stress_reversal ? ".q_amplitude_kpa"
                                                   : ".max_strain"),
             .allowed = "a level the material reaches within max_strain"});
      }
      if (stage_steps >= stage.max_steps) {
        throw input_error(
            fmt::format("{}: no end after max_steps = {} steps", stage.key, stage.max_steps),
            {.key = stage.key + ".max_steps"});
      }
      double fraction_done = 0.0;
      if (stage.cyclic()) {
        fraction_done = metrics.half_cycles() / (2.0 * std::max(stage.max_cycles, 1));
      } else {
        if (stage.target_strain) {
          fraction_done = magnitude / std::max(*stage.target_strain, 1e-300);
        }
        if (stage.target_q) {
          // q from its stage-start value towards the target (either way).
          const double from = controlled_stress(stage, start_stress);
          const double span = *stage.target_q - from;
          if (span != 0.0) {
            fraction_done =
                std::max(fraction_done, (controlled_stress(stage, current_stress()) - from) / span);
          }
        }
      }
      // The stage ends at whichever stop criterion comes first (usually long before
      // max_cycles): the progress, and so the ETA, follows the one nearest to its end.
      if (stage.stop.gamma_sa)
        fraction_done = std::max(fraction_done, magnitude / *stage.stop.gamma_sa);
      if (stage.stop.axial_strain) {
        fraction_done = std::max(fraction_done, std::abs(relative(kZZ)) / *stage.stop.axial_strain);
      }
      if (stage.stop.gamma_da) {
        fraction_done =
            std::max(fraction_done, metrics.running_double_amplitude() / *stage.stop.gamma_da);
      }
      if (stage.stop.ru) fraction_done = std::max(fraction_done, ru_ / *stage.stop.ru);
      if (stage.stop.l && (step_ & 255) == 0) {
        fraction_done = std::max(fraction_done, liquefaction_factor(state_) / *stage.stop.l);
      }
      progress = std::max(progress, std::min(fraction_done, 1.0));
      report_progress(progress);
    }
  }

  /// The first stop criterion of a standard stage met by the state after a step ("" if none).
  std::string met_stop_criterion(const Stage& stage, const Voigt6& relative, double magnitude,
                                 const CycleMetrics& metrics) const {
    if (stage.stop.gamma_sa && magnitude >= *stage.stop.gamma_sa) return "stop.gamma_sa";
    if (stage.stop.gamma_da && metrics.running_double_amplitude() >= *stage.stop.gamma_da) {
      return "stop.gamma_da";
    }
    if (stage.stop.axial_strain && std::abs(relative(kZZ)) >= *stage.stop.axial_strain) {
      return "stop.axial_strain";
    }
    if (stage.stop.ru && ru_ >= *stage.stop.ru) return "stop.r_u";
    if (stage.stop.l && liquefaction_factor(state_) >= *stage.stop.l) return "stop.l";
    return {};
  }

  StageMetrics run_reconsolidation(const Stage& stage) {
    const Voigt6 start_strain = strain_;
    const Voigt6 start_stress = current_stress();
    CycleMetrics metrics(stage.metrics, start_stress.head<3>().mean());
    ru_ = 0.0;
    const double change =
        std::max(std::abs(stage.target_sigma_v - start_stress(kZZ)), std::abs(start_stress(kXZ)));
    const long steps = std::max(1L, static_cast<long>(std::ceil(change / stage.stress_increment)));
    Voigt6 guess = Voigt6::Zero();
    for (long i = 0; i < steps; ++i) {
      if (cancelled()) return metrics.finish("cancelled");
      const Voigt6 stress = current_stress();
      const double remaining = static_cast<double>(steps - i);
      const StepControl control(
          {strain_component(kXX, 0), strain_component(kYY, 0),
           stress_component(kZZ, (stage.target_sigma_v - stress(kZZ)) / remaining),
           strain_component(kXY, 0), strain_component(kYZ, 0),
           stress_component(kXZ, -stress(kXZ) / remaining)});
      StepSolution solution = solve(stage, control, guess);
      guess = solution.strain_increment;
      record_step(std::move(solution), stage, start_strain, start_stress, metrics, false);
      report_progress(static_cast<double>(i + 1) / static_cast<double>(steps));
    }
    return metrics.finish("target");
  }

  StageMetrics run_general(const Stage& stage) {
    const Voigt6 start_strain = strain_;
    const Voigt6 start_stress = current_stress();
    CycleMetrics metrics(stage.metrics, start_stress.head<3>().mean());
    ru_ = 0.0;
    const StepControl nominal(stage.conditions);
    Voigt6 guess = nominal.all_strain() ? nominal.direct_strain() : Voigt6::Zero();
    std::vector<double> goals = nominal.stress_values(start_stress);
    for (long i = 0; i < stage.steps; ++i) {
      if (cancelled()) return metrics.finish("cancelled");
      for (std::size_t r = 0; r < goals.size(); ++r) {
        if (nominal.conditions()[r].on == On::stress) goals[r] += nominal.conditions()[r].target;
      }
      const StepControl control = nominal.aiming_at(goals, current_stress());
      StepSolution solution = solve(stage, control, guess);
      guess = solution.strain_increment;
      record_step(std::move(solution), stage, start_strain, start_stress, metrics, false);
      if (stage.stop.ru && ru_ >= *stage.stop.ru) return metrics.finish("stop.r_u");
      if (stage.stop.l && liquefaction_factor(state_) >= *stage.stop.l) {
        return metrics.finish("stop.l");
      }
      report_progress(static_cast<double>(i + 1) / static_cast<double>(stage.steps));
    }
    return metrics.finish("steps");
  }

  /// Steps of row interval i of a history (≥ 1).
  static long history_steps(const Stage& stage, std::size_t i) {
    const HistoryTable& table = *stage.history;
    long steps = stage.substeps;
    if (stage.time_increment) {
      const double span = table.time[i + 1] - table.time[i];
      steps = std::max(steps, static_cast<long>(std::ceil(span / *stage.time_increment - 1e-9)));
    }
    return std::max(1L, steps);
  }

  StageMetrics run_history(const Stage& stage) {
    const HistoryTable& table = *stage.history;
    const Voigt6 start_strain = strain_;
    const Voigt6 start_stress = current_stress();
    CycleMetrics metrics(stage.metrics, start_stress.head<3>().mean());
    ru_ = 0.0;
    // Rows: the table's columns first (targets set per step), then the held components and
    // constraints (targets zero), aimed at their stage-start values.
    std::vector<Condition> conditions;
    for (const HistoryColumn& column : table.columns) {
      conditions.push_back(column.on == On::strain ? strain_component(column.component, 0.0)
                                                   : stress_component(column.component, 0.0));
      conditions.back().label = column.name;
    }
    conditions.insert(conditions.end(), stage.conditions.begin(), stage.conditions.end());
    const StepControl nominal(conditions);
    std::vector<double> goals = nominal.stress_values(start_stress);
    long total = 0;
    for (std::size_t i = 0; i + 1 < table.time.size(); ++i) total += history_steps(stage, i);
    long done = 0;
    Voigt6 guess = Voigt6::Zero();
    for (std::size_t i = 0; i + 1 < table.time.size(); ++i) {
      const long steps = history_steps(stage, i);
      for (long j = 1; j <= steps; ++j) {
        if (cancelled()) return metrics.finish("cancelled");
        // Linear interpolation between rows i and i + 1; the last step lands on row i + 1.
        const double w = static_cast<double>(j) / static_cast<double>(steps);
        std::vector<Condition> step_conditions = nominal.conditions();
        for (std::size_t c = 0; c < table.columns.size(); ++c) {
          const HistoryColumn& column = table.columns[c];
          const double value =
              j == steps ? column.values[i + 1]
                         : column.values[i] + w * (column.values[i + 1] - column.values[i]);
          const double change = value - column.values[0];
          if (column.on == On::strain) {
            step_conditions[c].target =
                start_strain(column.component) + change - strain_(column.component);
          } else {
            goals[c] = start_stress(column.component) + change;
          }
        }
        const StepControl control =
            StepControl(std::move(step_conditions)).aiming_at(goals, current_stress());
        StepSolution solution = solve(stage, control, guess);
        guess = solution.strain_increment;
        record_step(std::move(solution), stage, start_strain, start_stress, metrics, false);
        if (stage.stop.ru && ru_ >= *stage.stop.ru) return metrics.finish("stop.r_u");
        if (stage.stop.l && liquefaction_factor(state_) >= *stage.stop.l) {
          return metrics.finish("stop.l");
        }
        report_progress(static_cast<double>(++done) / static_cast<double>(total));
      }
    }
    return metrics.finish("target");
  }

  const LabTest& test_;
  const RunHooks& hooks_;
  material::MaterialState state_;
  Voigt6 strain_ = Voigt6::Zero();
  long step_ = 0;
  int stage_index_ = 0;
  double ru_ = 0.0;
  TestResult result_;
  mutable long split_steps_ = 0;
  double initial_p_ = 0.0;
};

}  // namespace

const char* to_string(StageType type) {
  switch (type) {
    case StageType::triaxial:
      return "triaxial";
    case StageType::simple_shear:
      return "simple_shear";
    case StageType::torsional:
      return "torsional";
    case StageType::reconsolidation:
      return "reconsolidation";
    case StageType::general:
      return "general";
    case StageType::history:
      return "history";
  }
  return "?";
}

double liquefaction_factor(const material::MaterialState& state) {
  return material::state_variable(state, "l").value_or(0.0);
}

double state_parameter(const material::MaterialModel& model, const material::MaterialState& state) {
  return material::state_variable(model, state, "psi")
      .value_or(std::numeric_limits<double>::quiet_NaN());
}

TestResult run_test(const LabTest& test, const RunHooks& hooks) {
  if (test.stages.empty())
    throw input_error("a lab test needs at least one [[stage]]", {.key = "stage"});
  return TestRunner(test, hooks).run();
}

}  // namespace liquefy::lab
