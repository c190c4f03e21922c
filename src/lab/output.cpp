#include "lab/output.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>

#include "core/error.hpp"
#include "io/csv.hpp"
#include "lab/iso_error.hpp"

namespace liquefy::lab {
namespace {

constexpr double kToKpa = 1e-3;

nlohmann::json optional_json(const std::optional<double>& value) {
  return value ? nlohmann::json(*value) : nlohmann::json(nullptr);
}

std::string criterion_name(double criterion) {
  return fmt::format("{:g}pct", criterion * 100.0);
}

nlohmann::json criteria_json(const std::vector<double>& criteria,
                             const std::vector<std::optional<double>>& cycles) {
  nlohmann::json j = nlohmann::json::object();
  for (std::size_t i = 0; i < cycles.size() && i < criteria.size(); ++i) {
    j[criterion_name(criteria[i])] = optional_json(cycles[i]);
  }
  return j;
}

nlohmann::json stage_json(const Stage& stage, const StageMetrics& m) {
  nlohmann::json j;
  j["type"] = to_string(stage.type);
  j["drainage"] = stage.drainage == Drainage::undrained ? "undrained" : "drained";
  j["end"] = m.end_reason;
  j["steps"] = m.steps;
  j["half_cycles"] = m.half_cycles;
  j["cycles"] = 0.5 * m.half_cycles;
  j["amplitude_measure"] = stage.type == StageType::triaxial ? "eps_a" : "gamma_xz";
  j["reversal_steps"] = m.reversal_steps;
  j["amplitude_per_half_cycle"] = m.amplitude_per_half_cycle;
  j["gamma_sf_per_half_cycle"] = m.gamma_sf_per_half_cycle;
  j["double_amplitude_per_cycle"] = m.double_amplitude_per_cycle;
  j["cycles_to_initial_liquefaction"] = optional_json(m.cycles_to_liquefaction);
  j["initial_liquefaction_step"] =
      m.liquefaction_step ? nlohmann::json(*m.liquefaction_step) : nlohmann::json(nullptr);
  nlohmann::json criteria = nlohmann::json::object();
  for (std::size_t i = 0; i < m.cycles_to_amplitude.size(); ++i) {
    criteria[criterion_name(stage.metrics.amplitude_criteria[i])] =
        optional_json(m.cycles_to_amplitude[i]);
  }
  j["cycles_to_amplitude"] = criteria;
  j["cycles_to_double_amplitude"] =
      criteria_json(stage.metrics.double_amplitude_criteria, m.cycles_to_double_amplitude);
  j["cycles_to_gamma_sf"] = criteria_json(stage.metrics.gamma_sf_criteria, m.cycles_to_gamma_sf);
  j["l_per_half_cycle"] = m.l_per_half_cycle;
  j["max_r_u_per_half_cycle"] = m.max_ru_per_half_cycle;
  j["stop_half_cycle"] =
      m.stop_half_cycle ? nlohmann::json(*m.stop_half_cycle) : nlohmann::json(nullptr);
  if (m.first_semifluidized) {
    const SemifluidizedEntry& entry = *m.first_semifluidized;
    j["first_semifluidized"] = {{"step", entry.step},
                                {"cycle", entry.cycle},
                                {"p_in_kpa", entry.p_in * kToKpa},
                                {"p0_kpa", entry.p0 * kToKpa},
                                {"p_cyc", entry.p_cyc},
                                {"p_in_near_p0", entry.p_in_near_p0}};
  } else {
    j["first_semifluidized"] = nullptr;
  }
  j["r_u_threshold"] = stage.metrics.ru_threshold;
  j["p_th_kpa"] = stage.metrics.p_th * kToKpa;
  j["final_l"] = m.final_l;
  j["final_r_u"] = m.final_ru;
  j["max_r_u"] = m.max_ru;
  j["min_p_kpa"] = m.min_p * kToKpa;
  j["max_abs_strain"] = m.max_abs_strain;
  return j;
}

/// Per-stage extremes and end values of every column, for bound and closed-form checks.
class ColumnStatistics {
 public:
  void record(const StepRecord& r) {
    const auto row = results_row(r);
    if (r.step == 0) initial_ = row;
    if (r.stage != stage_ || min_.empty()) {
      if (!min_.empty()) flush();
      stage_ = r.stage;
      min_ = row;
      max_ = row;
    }
    for (std::size_t i = 0; i < row.size(); ++i) {
      min_[i] = std::fmin(min_[i], row[i]);
      max_[i] = std::fmax(max_[i], row[i]);
    }
    last_ = row;
  }
  void finish(std::map<std::string, double>& q) {
    if (!min_.empty()) flush();
    const auto& names = results_columns();
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (!initial_.empty()) q["initial." + names[i]] = initial_[i];
      if (!last_.empty()) q["final." + names[i]] = last_[i];
    }
    q.insert(stage_values_.begin(), stage_values_.end());
  }

 private:
  void flush() {
    const auto& names = results_columns();
    for (std::size_t i = 0; i < names.size(); ++i) {
      const std::string prefix = fmt::format("stage.{}.", stage_);
      stage_values_[prefix + "min." + names[i]] = min_[i];
      stage_values_[prefix + "max." + names[i]] = max_[i];
      stage_values_[prefix + "final." + names[i]] = last_[i];
    }
  }
  int stage_ = -1;
  std::vector<double> initial_, last_, min_, max_;
  std::map<std::string, double> stage_values_;
};

/// iso_error.csv (one row per grid point) and iso_error.* quantities.
void write_iso_error(const LabCase& lab_case, RunOutput& output, const std::filesystem::path* dir) {
  const auto map = iso_error_map(lab_case.test.model, output.result.final_state,
                                 lab_case.test.integration, *lab_case.iso_error);
  std::optional<io::CsvWriter> csv;
  if (dir) {
    csv.emplace(
        *dir / "iso_error.csv",
        std::vector<std::string>{"d_eps_a", "d_eps_r", "error", "error_pct", "substeps", "failed"});
  }
  double largest = 0.0;
  int below_1pct = 0;
  int counted = 0;
  int failed = 0;
  for (const auto& point : map) {
    if (csv) {
      csv->row({point.d_eps_a, point.d_eps_r, point.error, 100.0 * point.error,
                static_cast<double>(point.substeps), point.failed ? 1.0 : 0.0});
    }
    if (point.d_eps_a == 0.0 && point.d_eps_r == 0.0) continue;
    ++counted;
    largest = std::max(largest, point.error);
    if (point.error < 0.01) ++below_1pct;
    if (point.failed) ++failed;
  }
  if (csv) csv->finalize();
  output.quantities["iso_error.max"] = largest;
  output.quantities["iso_error.fraction_below_1pct"] =
      counted > 0 ? static_cast<double>(below_1pct) / counted : 1.0;
  output.quantities["iso_error.failed_points"] = failed;
  // The error of the smallest non-zero increment along Δε_a (the grid's inner ring).
  const int n = lab_case.iso_error->points;
  const auto centre = static_cast<std::size_t>((n / 2) * n + n / 2);
  if (n % 2 == 1 && centre + 1 < map.size()) {
    output.quantities["iso_error.inner_ring_max"] =
        std::max({map[centre + 1].error, map[centre - 1].error,
                  map[centre + static_cast<std::size_t>(n)].error,
                  map[centre - static_cast<std::size_t>(n)].error});
  }
}

}  // namespace

const std::vector<io::ColumnDoc>& results_column_docs() {
  // Compression positive, as everywhere in Liquefy; strains are fractions (0.01 = 1 %).
  static const std::vector<io::ColumnDoc> columns{
      {"step", "step number in the whole test; 0 is the initial state"},
      {"stage", "stage index (0 = first [[stage]])"},
      {"cycle", "N: completed half-cycles of the stage / 2"},
      {"eps_xx", "normal strain ε_xx since the test start"},
      {"eps_yy", "normal strain ε_yy"},
      {"eps_zz", "normal strain ε_zz (vertical, axial)"},
      {"gamma_xy", "engineering shear strain γ_xy = 2 ε_xy"},
      {"gamma_yz", "engineering shear strain γ_yz"},
      {"gamma_xz", "engineering shear strain γ_xz (simple shear, torsion)"},
      {"sig_xx_kpa", "effective normal stress σ′_xx, kPa"},
      {"sig_yy_kpa", "effective normal stress σ′_yy, kPa"},
      {"sig_zz_kpa", "effective normal stress σ′_zz (vertical, axial), kPa"},
      {"tau_xy_kpa", "shear stress τ_xy, kPa"},
      {"tau_yz_kpa", "shear stress τ_yz, kPa"},
      {"tau_xz_kpa", "shear stress τ_xz, kPa"},
      {"p_kpa", "mean effective stress p′ = (σ′_xx + σ′_yy + σ′_zz) / 3, kPa"},
      {"q_kpa", "deviator q = σ′_zz − σ′_xx (negative in extension), kPa"},
      {"eps_a", "axial strain ε_a = ε_zz"},
      {"eps_v", "volumetric strain ε_v = ε_xx + ε_yy + ε_zz"},
      {"eps_q", "deviatoric strain ε_q = 2/3 (ε_zz − ε_xx)"},
      {"void_ratio", "void ratio e"},
      {"psi", "state parameter ψ = e − e_c(p′); empty for models without a critical state"},
      {"r_u",
       "excess pore pressure ratio since the stage start: Δu/p′_0 with Δu = −Δσ′_xx in "
       "triaxial (constant cell pressure), 1 − σ′_v/σ′_v0 in simple shear, 1 − p′/p′_0 "
       "otherwise; 0 in drained stages"},
      {"l", "strain liquefaction factor l of SANISAND-Sf (0 for other models)"},
      {"substeps", "material sub-increments taken in the step"},
      {"eta", "stress ratio η = q / p′"},
      {"iterations", "mixed-control iterations of the step"},
      {"reversal", "1 on the step where the loading direction reversed, else 0"},
  };
  return columns;
}

const std::vector<std::string>& results_columns() {
  static const std::vector<std::string> columns = [] {
    std::vector<std::string> names;
    for (const auto& c : results_column_docs()) names.push_back(c.name);
    return names;
  }();
  return columns;
}

std::vector<std::string> quantity_names(const LabCase& lab_case) {
  std::vector<std::string> names{"steps",       "unreliable_steps",    "loose_steps",
                                 "split_steps", "largest_residual_pa", "final.l"};
  for (const auto& column : results_columns()) {
    names.push_back("initial." + column);
    names.push_back("final." + column);
  }
  for (std::size_t k = 0; k < lab_case.test.stages.size(); ++k) {
    const std::string prefix = fmt::format("stage.{}.", k);
    for (const char* metric : {"cycles_to_liquefaction",
                               "half_cycles",
                               "cycles",
                               "steps",
                               "final_l",
                               "final_r_u",
                               "max_r_u",
                               "min_p_kpa",
                               "max_abs_strain",
                               "gamma_sa.<n>",
                               "gamma_sf.<n>",
                               "gamma_da.<n>",
                               "gamma_sf_total",
                               "l.<n>",
                               "cycles_at_stop",
                               "gamma_sf_at_stop",
                               "gamma_sa_at_stop",
                               "first_sf_p_cyc",
                               "first_sf_p_in_kpa",
                               "first_sf_p_in_near_p0"}) {
      names.push_back(prefix + metric);
    }
    const auto& options = lab_case.test.stages[k].metrics;
    for (const auto& [name, criteria] :
         {std::pair{"cycles_to_gamma_sa_", &options.amplitude_criteria},
          std::pair{"cycles_to_gamma_da_", &options.double_amplitude_criteria},
          std::pair{"cycles_to_gamma_sf_", &options.gamma_sf_criteria}}) {
      for (double criterion : *criteria) {
        names.push_back(prefix + name + criterion_name(criterion));
      }
    }
    for (const auto& column : results_columns()) {
      for (const char* statistic : {"min.", "max.", "final."}) {
        names.push_back(prefix + statistic + column);
      }
    }
  }
  if (lab_case.iso_error) {
    for (const char* name : {"iso_error.max", "iso_error.fraction_below_1pct",
                             "iso_error.failed_points", "iso_error.inner_ring_max"}) {
      names.emplace_back(name);
    }
  }
  return names;
}

std::vector<double> results_row(const StepRecord& r) {
  const double p = r.stress.head<3>().mean();
  const double q = r.stress(2) - r.stress(0);
  return {static_cast<double>(r.step),
          static_cast<double>(r.stage),
          r.cycle,
          r.strain(0),
          r.strain(1),
          r.strain(2),
          r.strain(3),
          r.strain(4),
          r.strain(5),
          r.stress(0) * kToKpa,
          r.stress(1) * kToKpa,
          r.stress(2) * kToKpa,
          r.stress(3) * kToKpa,
          r.stress(4) * kToKpa,
          r.stress(5) * kToKpa,
          p * kToKpa,
          q * kToKpa,
          r.strain(2),
          r.strain.head<3>().sum(),
          2.0 / 3.0 * (r.strain(2) - r.strain(0)),
          r.void_ratio,
          r.psi,
          r.ru,
          r.l,
          static_cast<double>(r.substeps),
          p != 0.0 ? q / p : 0.0,
          static_cast<double>(r.iterations),
          r.reversal ? 1.0 : 0.0};
}

void add_metric_quantities(const std::vector<StageMetrics>& stages,
                           std::map<std::string, double>& q) {
  for (std::size_t k = 0; k < stages.size(); ++k) {
    const StageMetrics& m = stages[k];
    const std::string prefix = fmt::format("stage.{}.", k);
    if (m.cycles_to_liquefaction) q[prefix + "cycles_to_liquefaction"] = *m.cycles_to_liquefaction;
    auto add_criteria = [&](const std::string& name, const std::vector<double>& criteria,
                            const std::vector<std::optional<double>>& cycles) {
      for (std::size_t i = 0; i < cycles.size() && i < criteria.size(); ++i) {
        if (cycles[i]) q[prefix + name + criterion_name(criteria[i])] = *cycles[i];
      }
    };
    add_criteria("cycles_to_gamma_sa_", m.options.amplitude_criteria, m.cycles_to_amplitude);
    add_criteria("cycles_to_gamma_da_", m.options.double_amplitude_criteria,
                 m.cycles_to_double_amplitude);
    add_criteria("cycles_to_gamma_sf_", m.options.gamma_sf_criteria, m.cycles_to_gamma_sf);
    for (std::size_t i = 0; i < m.l_per_half_cycle.size(); ++i) {
      q[fmt::format("{}l.{}", prefix, i)] = m.l_per_half_cycle[i];
    }
    if (m.stop_half_cycle) {
      const auto index = static_cast<std::size_t>(*m.stop_half_cycle);
      q[prefix + "cycles_at_stop"] = 0.5 * *m.stop_half_cycle;
      if (index < m.gamma_sf_per_half_cycle.size()) {
        q[prefix + "gamma_sf_at_stop"] = m.gamma_sf_per_half_cycle[index];
        q[prefix + "gamma_sa_at_stop"] = m.amplitude_per_half_cycle[index];
      }
    }
    if (m.first_semifluidized) {
      q[prefix + "first_sf_p_cyc"] = m.first_semifluidized->p_cyc;
      q[prefix + "first_sf_p_in_kpa"] = m.first_semifluidized->p_in * kToKpa;
      q[prefix + "first_sf_p_in_near_p0"] = m.first_semifluidized->p_in_near_p0 ? 1.0 : 0.0;
    }
    q[prefix + "half_cycles"] = m.half_cycles;
    q[prefix + "cycles"] = 0.5 * m.half_cycles;
    q[prefix + "steps"] = static_cast<double>(m.steps);
    q[prefix + "final_l"] = m.final_l;
    q[prefix + "final_r_u"] = m.final_ru;
    q[prefix + "max_r_u"] = m.max_ru;
    q[prefix + "min_p_kpa"] = m.min_p * kToKpa;
    q[prefix + "max_abs_strain"] = m.max_abs_strain;
    for (std::size_t i = 0; i < m.amplitude_per_half_cycle.size(); ++i) {
      q[fmt::format("{}gamma_sa.{}", prefix, i)] = m.amplitude_per_half_cycle[i];
      q[fmt::format("{}gamma_sf.{}", prefix, i)] = m.gamma_sf_per_half_cycle[i];
    }
    for (std::size_t i = 0; i < m.double_amplitude_per_cycle.size(); ++i) {
      q[fmt::format("{}gamma_da.{}", prefix, i)] = m.double_amplitude_per_cycle[i];
    }
    if (!m.gamma_sf_per_half_cycle.empty()) {
      double total = 0.0;
      for (double g : m.gamma_sf_per_half_cycle) total += g;
      q[prefix + "gamma_sf_total"] = total;
    }
  }
  if (!stages.empty()) q["final.l"] = stages.back().final_l;
}

StepDecimator::StepDecimator(const LabCase& lab_case, std::function<void(const StepRecord&)> write)
    : options_(lab_case.output), write_(std::move(write)) {
  for (const Stage& stage : lab_case.test.stages)
    ru_thresholds_.push_back(stage.metrics.ru_threshold);
}

bool StepDecimator::keep(const StepRecord& r) {
  // The event is noted whatever else keeps the step.
  const bool liquefied = r.stage != liquefied_stage_ && r.stage >= 0 &&
                         static_cast<std::size_t>(r.stage) < ru_thresholds_.size() &&
                         r.ru >= ru_thresholds_[static_cast<std::size_t>(r.stage)];
  if (liquefied) liquefied_stage_ = r.stage;
  if (!last_written_ || r.step == 0 || r.reversal || r.unreliable || liquefied) return true;
  if (options_.every > 0 && r.step % options_.every == 0) return true;
  // A relative slack so that a change equal to the threshold (a fixed increment) is not lost
  // to the round-off of differencing accumulated strains.
  constexpr double slack = 1.0 - 1e-9;
  if (options_.strain_change > 0.0 &&
      (r.strain - last_written_->strain).cwiseAbs().maxCoeff() >= slack * options_.strain_change) {
    return true;
  }
  return options_.stress_change > 0.0 &&
         (r.stress - last_written_->stress).cwiseAbs().maxCoeff() >= slack * options_.stress_change;
}

void StepDecimator::write(const StepRecord& r) {
  write_(r);
  last_written_ = r;
}

void StepDecimator::record(const StepRecord& r) {
  if (pending_ && pending_->stage != r.stage) {
    write(*pending_);
    pending_.reset();
  }
  if (keep(r)) {
    write(r);
    pending_.reset();
  } else {
    pending_ = r;
  }
}

void StepDecimator::close() {
  if (pending_) write(*pending_);
  pending_.reset();
}

namespace {

/// One run, with files in `*dir` or (null) none.
RunOutput run_lab_case(const LabCase& lab_case, const std::filesystem::path* dir,
                       const RunHooks& hooks) {
  std::optional<io::CsvWriter> csv;
  if (dir) {
    std::filesystem::create_directories(*dir);
    csv.emplace(*dir / "results.csv", results_columns());
  }
  StepDecimator recorder(lab_case, [&csv](const StepRecord& r) {
    if (csv) csv->row(results_row(r));
  });
  ColumnStatistics statistics;
  RunHooks inner = hooks;
  std::vector<StageMetrics> completed;
  inner.on_step = [&](const StepRecord& r) {
    if (csv) recorder.record(r);
    statistics.record(r);
    if (hooks.on_step) hooks.on_step(r);
  };
  inner.on_stage = [&](const StageMetrics& m) {
    completed.push_back(m);
    if (hooks.on_stage) hooks.on_stage(m);
  };

  nlohmann::json metrics;
  metrics["model"] = lab_case.model_label;
  metrics["model_name"] = std::string(material::model_name(lab_case.test.model));
  metrics["columns"] = results_columns();
  // The parameters as used (a sweep member's run.json has none): plots draw the material's
  // critical-state lines from them.
  metrics["material"] = material::material_json(lab_case.material);
  RunOutput output;
  auto write_metrics = [&](const std::vector<StageMetrics>& stages) {
    nlohmann::json list = nlohmann::json::array();
    for (std::size_t k = 0; k < stages.size(); ++k) {
      list.push_back(stage_json(lab_case.test.stages[k], stages[k]));
    }
    metrics["stages"] = list;
    output.metrics_json = metrics.dump(2) + "\n";
    if (dir) io::write_file_atomically(*dir / "metrics.json", output.metrics_json);
  };
  try {
    output.result = run_test(lab_case.test, inner);
  } catch (const Error& e) {
    recorder.close();
    if (csv) csv->finalize();
    metrics["error"] = e.what();
    metrics["completed"] = false;
    write_metrics(completed);
    throw;
  }
  recorder.close();
  if (csv) csv->finalize();
  metrics["steps"] = output.result.steps;
  metrics["unreliable_steps"] = output.result.unreliable_steps;
  metrics["loose_steps"] = output.result.loose_steps;
  metrics["split_steps"] = output.result.split_steps;
  metrics["largest_residual_pa"] = output.result.largest_residual;
  metrics["cancelled"] = output.result.cancelled;
  metrics["completed"] = !output.result.cancelled;
  write_metrics(output.result.stages);
  add_metric_quantities(output.result.stages, output.quantities);
  statistics.finish(output.quantities);
  output.quantities["steps"] = static_cast<double>(output.result.steps);
  output.quantities["unreliable_steps"] = static_cast<double>(output.result.unreliable_steps);
  output.quantities["loose_steps"] = static_cast<double>(output.result.loose_steps);
  output.quantities["split_steps"] = static_cast<double>(output.result.split_steps);
  output.quantities["largest_residual_pa"] = output.result.largest_residual;
  if (!output.result.stages.empty())
    output.quantities["final.l"] = output.result.stages.back().final_l;
  if (lab_case.iso_error && !output.result.cancelled) {
    write_iso_error(lab_case, output, dir);
  }
  return output;
}

}  // namespace

RunOutput run_case(const LabCase& lab_case, const std::filesystem::path& dir,
                   const RunHooks& hooks) {
  return run_lab_case(lab_case, &dir, hooks);
}

RunOutput run_case_in_memory(const LabCase& lab_case, const RunHooks& hooks) {
  return run_lab_case(lab_case, nullptr, hooks);
}

}  // namespace liquefy::lab
