#include "calibrate/evaluation.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <numeric>
#include <thread>

#include "core/cancel.hpp"
#include "core/error.hpp"
#include "io/case_file.hpp"
#include "lab/case.hpp"
#include "lab/output.hpp"
#include "lab/sweep.hpp"

namespace liquefy::calibrate {
namespace {

bool is_cycle_metric(Metric metric) {
  return metric == Metric::cycles_to_amplitude || metric == Metric::cycles_to_double_amplitude ||
         metric == Metric::cycles_to_initial_liquefaction || metric == Metric::cycles_to_gamma_sf ||
         metric == Metric::cycles_to_l;
}

void add_level(std::vector<double>& levels, double level) {
  if (std::find(levels.begin(), levels.end(), level) == levels.end()) levels.push_back(level);
}

/// The lab's N for a criterion it was asked to track.
std::optional<double> criterion_cycles(const std::vector<double>& criteria,
                                       const std::vector<std::optional<double>>& cycles,
                                       double level) {
  for (std::size_t i = 0; i < criteria.size() && i < cycles.size(); ++i) {
    if (criteria[i] == level) return cycles[i];
  }
  return std::nullopt;
}

/// N at which a per-half-cycle series first reaches `level`, interpolated within the
/// half-cycle: (i − 1 + t)/2 with t the fraction of the rise from the previous half-cycle's
/// value (0 before the first). Equals the lab's i/2 when the half-cycle's value is the
/// level itself, and moves continuously as the crossing shifts from one half-cycle to the next.
std::optional<double> interpolated_crossing(const std::vector<double>& series, double level) {
  for (std::size_t i = 0; i < series.size(); ++i) {
    if (!(series[i] >= level)) continue;
    const double previous = i > 0 ? series[i - 1] : 0.0;
    const double rise = series[i] - previous;
    const double t = rise > 0.0 ? std::clamp((level - previous) / rise, 0.0, 1.0) : 1.0;
    return std::max(0.0, (static_cast<double>(i) - 1.0 + t) / 2.0);
  }
  return std::nullopt;
}

/// Peak-to-peak strain of each half-cycle with the one before it (the lab's sliding cycle).
std::vector<double> double_amplitude_series(const lab::StageMetrics& m) {
  std::vector<double> series;
  const auto& lo = m.min_strain_per_half_cycle;
  const auto& hi = m.max_strain_per_half_cycle;
  for (std::size_t i = 0; i < lo.size() && i < hi.size(); ++i) {
    const double high = i > 0 ? std::max(hi[i], hi[i - 1]) : hi[i];
    const double low = i > 0 ? std::min(lo[i], lo[i - 1]) : lo[i];
    series.push_back(high - low);
  }
  return series;
}

/// y of the polyline (xs, ys) at x: the first segment that brackets x, else the nearer end
/// (flat extrapolation, so a model that stops short of the data still scores continuously).
double polyline_at(const std::vector<double>& xs, const std::vector<double>& ys, double x) {
  for (std::size_t i = 0; i + 1 < xs.size(); ++i) {
    const double a = xs[i], b = xs[i + 1];
    if ((a <= x && x <= b) || (b <= x && x <= a)) {
      const double t = b != a ? (x - a) / (b - a) : 0.0;
      return ys[i] + t * (ys[i + 1] - ys[i]);
    }
  }
  const double first = std::abs(xs.front() - x), last = std::abs(xs.back() - x);
  return first <= last ? ys.front() : ys.back();
}

/// Distance from (x, y) to the polyline, in scaled units.
double polyline_distance(const std::vector<double>& xs, const std::vector<double>& ys, double x,
                         double y, double x_scale, double y_scale) {
  double best = std::numeric_limits<double>::infinity();
  const double px = x / x_scale, py = y / y_scale;
  for (std::size_t i = 0; i + 1 < xs.size(); ++i) {
    const double ax = xs[i] / x_scale, ay = ys[i] / y_scale;
    const double dx = xs[i + 1] / x_scale - ax, dy = ys[i + 1] / y_scale - ay;
    const double length2 = dx * dx + dy * dy;
    const double t =
        length2 > 0.0 ? std::clamp(((px - ax) * dx + (py - ay) * dy) / length2, 0.0, 1.0) : 0.0;
    const double ex = ax + t * dx - px, ey = ay + t * dy - py;
    best = std::min(best, ex * ex + ey * ey);
  }
  if (xs.size() == 1) {
    const double ex = xs[0] / x_scale - px, ey = ys[0] / y_scale - py;
    best = ex * ex + ey * ey;
  }
  return std::sqrt(best);
}

MemberResult curve_result(const Target& target, const RunResult& run, double missing_penalty) {
  MemberResult result;
  const CurveData& curve = *target.curve;
  const auto x_it = run.columns.find(curve.x);
  const auto y_it = run.columns.find(curve.y);
  std::vector<double> xs, ys;
  if (x_it != run.columns.end() && y_it != run.columns.end()) {
    for (std::size_t i = 0; i < x_it->second.size(); ++i) {
      if (curve.stage && run.row_stage[i] != *curve.stage) continue;
      xs.push_back(x_it->second[i]);
      ys.push_back(y_it->second[i]);
    }
  }
  const double tolerance = target.tolerance.value_or(target.rel_tolerance);
  if (xs.empty()) {
    result.note = "the run has no steps for the curve";
    result.residuals = {missing_penalty};
    return result;
  }
  double weight_sum = 0.0, sum = 0.0;
  for (std::size_t k = 0; k < curve.xs.size(); ++k) {
    const double d =
        curve.nearest
            ? polyline_distance(xs, ys, curve.xs[k], curve.ys[k], curve.x_scale, curve.y_scale)
            : (polyline_at(xs, ys, curve.xs[k]) - curve.ys[k]) / curve.y_scale;
    const double r = std::sqrt(curve.weights[k]) * d / tolerance;
    result.residuals.push_back(r);
    weight_sum += curve.weights[k];
    sum += curve.weights[k] * d * d;
  }
  // The residuals enter the objective as a weighted mean (see score()); the member's value is
  // the weighted RMS deviation in scaled units.
  result.value = weight_sum > 0.0 ? std::sqrt(sum / weight_sum) : 0.0;
  result.smooth = result.value;
  result.used = *result.value;
  result.reached = true;
  return result;
}

/// The number of [[stage]] tables of a lab case (0 when it cannot be parsed: the run
/// itself then reports the error).
std::size_t stage_count(const std::string& case_text) {
  try {
    const toml::table table = toml::parse(case_text);
    const toml::array* stages = table["stage"].as_array();
    return stages == nullptr ? 0 : stages->size();
  } catch (const toml::parse_error&) {
    return 0;
  }
}

MemberResult unchecked_member_result(const Target& target, std::size_t member, const RunResult& run,
                                     double missing_penalty);

}  // namespace

MemberResult member_result(const Target& target, std::size_t member, const RunResult& run,
                           double missing_penalty) {
  MemberResult result = unchecked_member_result(target, member, run, missing_penalty);
  // A NaN or infinite residual (a run whose output holds one) would reach NLopt, whose
  // simplex and trust-region steps do not survive it: it counts as a missing result.
  if (std::all_of(result.residuals.begin(), result.residuals.end(),
                  [](double r) { return std::isfinite(r); }))
    return result;
  MemberResult missing;
  missing.note = "the run's result is not finite (NaN or infinity): counted as missing";
  missing.residuals = {missing_penalty};
  return missing;
}

namespace {

MemberResult unchecked_member_result(const Target& target, std::size_t member, const RunResult& run,
                                     double missing_penalty) {
  if (!run.error.empty()) {
    MemberResult failed;
    failed.note = "the run failed: " + run.error;
    failed.residuals = {missing_penalty};
    return failed;
  }
  if (target.metric == Metric::curve) return curve_result(target, run, missing_penalty);

  MemberResult result;
  const double goal = target.members[member].target;
  const std::size_t k = target.last_stage && !run.stages.empty()
                            ? run.stages.size() - 1
                            : static_cast<std::size_t>(target.stage);
  if (k >= run.stages.size()) {
    result.note = fmt::format("the run ended before stage {}", k);
    result.residuals = {missing_penalty};
    return result;
  }
  const lab::StageMetrics& m = run.stages[k];
  const double level = target.level;
  switch (target.metric) {
    case Metric::cycles_to_amplitude:
      result.value = criterion_cycles(m.options.amplitude_criteria, m.cycles_to_amplitude, level);
      result.smooth = interpolated_crossing(m.amplitude_per_half_cycle, level);
      break;
    case Metric::cycles_to_double_amplitude:
      result.value = criterion_cycles(m.options.double_amplitude_criteria,
                                      m.cycles_to_double_amplitude, level);
      result.smooth = interpolated_crossing(double_amplitude_series(m), level);
      break;
    case Metric::cycles_to_initial_liquefaction:
      result.value = m.cycles_to_liquefaction;
      result.smooth = interpolated_crossing(m.max_ru_per_half_cycle, m.options.ru_threshold);
      if (!result.smooth) result.smooth = result.value;  // liquefied by the p' ratio instead
      break;
    case Metric::cycles_to_gamma_sf:
      result.value = criterion_cycles(m.options.gamma_sf_criteria, m.cycles_to_gamma_sf, level);
      result.smooth = interpolated_crossing(m.gamma_sf_per_half_cycle, level);
      break;
    case Metric::cycles_to_l: {
      // The lab's N: half-cycles completed before the one in which l reaches the level.
      const auto& ls = m.l_per_half_cycle;
      for (std::size_t i = 0; i < ls.size(); ++i) {
        if (ls[i] >= level) {
          result.value = 0.5 * static_cast<double>(i);
          break;
        }
      }
      result.smooth = interpolated_crossing(ls, level);
      break;
    }
    case Metric::gamma_sf_at_l: {
      const auto& ls = m.l_per_half_cycle;
      const auto& gs = m.gamma_sf_per_half_cycle;
      for (std::size_t i = 0; i < ls.size() && i < gs.size(); ++i) {
        if (!(ls[i] >= level)) continue;
        result.value = gs[i];
        const double l0 = i > 0 ? ls[i - 1] : 0.0, g0 = i > 0 ? gs[i - 1] : 0.0;
        const double t = ls[i] > l0 ? std::clamp((level - l0) / (ls[i] - l0), 0.0, 1.0) : 1.0;
        result.smooth = g0 + t * (gs[i] - g0);
        break;
      }
      break;
    }
    case Metric::final_l:
      result.value = m.final_l;
      result.smooth = m.final_l;
      break;
    case Metric::quantity: {
      const auto it = run.quantities.find(target.quantity);
      if (it != run.quantities.end()) result.value = result.smooth = it->second;
      break;
    }
    case Metric::curve:
      break;
  }
  const double tolerance = target.tolerance_for(goal);
  const std::optional<double>& chosen = target.smooth ? result.smooth : result.value;
  if (chosen && result.value) {
    result.reached = true;
    result.used = *chosen;
    result.residuals = {(result.used - goal) / tolerance};
    return result;
  }
  if (is_cycle_metric(target.metric) && k < run.max_cycles.size()) {
    // Not reached within the stage's cycles: N ≥ max_cycles; the residual uses the cap, so
    // the objective still says in which direction to go.
    const double cap = run.max_cycles[k];
    result.used = cap;
    result.note = fmt::format("not reached within {} cycles", run.max_cycles[k]);
    result.residuals = {(cap - goal) / tolerance};
    return result;
  }
  result.note = target.metric == Metric::quantity
                    ? fmt::format("the run has no quantity '{}'", target.quantity)
                    : "not reached";
  result.residuals = {missing_penalty};
  return result;
}

}  // namespace

Evaluator::Evaluator(const Spec& spec, unsigned threads)
    : spec_(spec), threads_(lab::sweep_threads(threads)) {
  std::map<std::string, std::size_t> index;
  plan_of_.resize(spec.targets.size());
  for (std::size_t t = 0; t < spec.targets.size(); ++t) {
    const Target& target = spec.targets[t];
    for (const Member& member : target.members) {
      std::vector<std::string> overrides = target.overrides;
      overrides.insert(overrides.end(), member.overrides.begin(), member.overrides.end());
      // Runs with the same case and the same values are one run, whatever the order of the
      // overrides (the last one of a key wins, as in the lab).
      std::map<std::string, std::string> canonical;
      for (const auto& o : overrides) canonical[o.substr(0, o.find('='))] = o;
      std::string key = target.case_text;
      for (const auto& [k, o] : canonical) key += '\x1f' + o;
      // Metrics read up to where they are reached share a run with targets that need the run
      // to finish the half-cycle of its stop criterion; metrics of the run's end do not.
      const bool end_dependent = target.metric == Metric::final_l ||
                                 target.metric == Metric::quantity ||
                                 target.metric == Metric::curve;
      if (end_dependent)
        key +=
            "\x1e"
            "end";
      // Finishing a stage's half-cycle changes where a later stage starts: a run of a case
      // with later stages is then shared only by targets that ask for the same.
      if (target.metric == Metric::gamma_sf_at_l &&
          stage_count(target.case_text) > static_cast<std::size_t>(target.stage) + 1) {
        key += fmt::format("\x1d{}", target.stage);
      }
      auto [it, inserted] = index.emplace(key, plans_.size());
      if (inserted) {
        RunPlan plan;
        plan.target = t;
        plan.overrides = overrides;
        plans_.push_back(std::move(plan));
      }
      RunPlan& plan = plans_[it->second];
      if (target.metric == Metric::gamma_sf_at_l) plan.finish_half_cycle.insert(target.stage);
      const int stage = target.stage;
      switch (target.metric) {
        case Metric::cycles_to_amplitude:
          add_level(plan.amplitude[stage], target.level);
          break;
        case Metric::cycles_to_double_amplitude:
          add_level(plan.double_amplitude[stage], target.level);
          break;
        case Metric::cycles_to_gamma_sf:
          add_level(plan.gamma_sf[stage], target.level);
          break;
        case Metric::curve:
          for (const auto& column : {target.curve->x, target.curve->y}) {
            if (std::find(plan.columns.begin(), plan.columns.end(), column) == plan.columns.end())
              plan.columns.push_back(column);
          }
          break;
        default:
          break;
      }
      plan_of_[t].push_back(it->second);
    }
  }
  last_seconds_.assign(plans_.size(), 0.0);
}

RunResult Evaluator::run(const RunPlan& plan, const std::vector<double>& values) const {
  RunResult result;
  const auto start = std::chrono::steady_clock::now();
  const Target& target = spec_.targets[plan.target];
  std::vector<std::string> overrides;
  for (std::size_t i = 0; i < spec_.parameters.size(); ++i) {
    overrides.push_back(override_text(spec_.parameters[i].key, values[i]));
  }
  overrides.insert(overrides.end(), spec_.settings.lab_set.begin(), spec_.settings.lab_set.end());
  overrides.insert(overrides.end(), plan.overrides.begin(), plan.overrides.end());
  try {
    io::CaseFile file = io::CaseFile::parse(target.case_text, target.case_name, overrides);
    auto root = file.root();
    lab::LabCase lab_case = lab::read_lab_case(root);
    auto& stages = lab_case.test.stages;
    for (std::size_t k = 0; k < stages.size(); ++k) {
      const int stage = static_cast<int>(k);
      auto& metrics = stages[k].metrics;
      if (auto it = plan.amplitude.find(stage); it != plan.amplitude.end())
        for (double level : it->second) add_level(metrics.amplitude_criteria, level);
      if (auto it = plan.double_amplitude.find(stage); it != plan.double_amplitude.end())
        for (double level : it->second) add_level(metrics.double_amplitude_criteria, level);
      if (auto it = plan.gamma_sf.find(stage); it != plan.gamma_sf.end())
        for (double level : it->second) add_level(metrics.gamma_sf_criteria, level);
      // γ_sf of the half-cycle in which l reaches a level: that half-cycle must be complete.
      if (plan.finish_half_cycle.contains(stage)) stages[k].stop.at_half_cycle_end = true;
      result.max_cycles.push_back(stages[k].max_cycles);
    }
    std::vector<std::size_t> column_index;
    const auto& names = lab::results_columns();
    for (const auto& column : plan.columns) {
      const auto it = std::find(names.begin(), names.end(), column);
      if (it == names.end()) {
        throw input_error(fmt::format("no results column '{}'", column),
                          {.key = target.key, .value = column});
      }
      column_index.push_back(static_cast<std::size_t>(it - names.begin()));
      result.columns[column];
    }
    lab::RunHooks hooks;
    hooks.cancelled = [] { return cancel::requested(); };
    if (!column_index.empty()) {
      hooks.on_step = [&](const lab::StepRecord& record) {
        const std::vector<double> row = lab::results_row(record);
        for (std::size_t c = 0; c < column_index.size(); ++c) {
          result.columns[plan.columns[c]].push_back(row[column_index[c]]);
        }
        result.row_stage.push_back(record.stage);
      };
    }
    lab::RunOutput output = lab::run_case_in_memory(lab_case, hooks);
    result.stages = std::move(output.result.stages);
    result.cancelled = output.result.cancelled;
    result.quantities = std::move(output.quantities);
  } catch (const Error& e) {
    if (e.kind() == ErrorKind::internal) throw;
    result.error = e.what();
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

void Evaluator::score(Evaluation& evaluation,
                      const std::vector<std::shared_ptr<const RunResult>>& runs) const {
  evaluation.objective = 0.0;
  evaluation.targets.assign(spec_.targets.size(), {});
  for (std::size_t t = 0; t < spec_.targets.size(); ++t) {
    const Target& target = spec_.targets[t];
    double weight_sum = 0.0;
    if (target.curve) {
      weight_sum = std::accumulate(target.curve->weights.begin(), target.curve->weights.end(), 0.0);
    }
    for (std::size_t j = 0; j < target.members.size(); ++j) {
      const RunResult& run = *runs[plan_of_[t][j]];
      MemberResult member = member_result(target, j, run, spec_.settings.missing_penalty);
      double squares = 0.0;
      for (double r : member.residuals) squares += r * r;
      const bool mean = target.curve && member.reached && weight_sum > 0.0;
      evaluation.objective += target.weight * (mean ? squares / weight_sum : squares);
      if (!run.error.empty()) evaluation.failed = true;
      if (run.cancelled) evaluation.cancelled = true;
      evaluation.targets[t].push_back(std::move(member));
    }
  }
}

std::vector<Evaluation> Evaluator::evaluate(const std::vector<std::vector<double>>& parameter_sets,
                                            bool keep_runs) {
  const std::size_t plans = plans_.size();
  // Longest runs first (as measured last time), so the pool's threads finish together.
  std::vector<std::size_t> order(plans);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return last_seconds_[a] > last_seconds_[b];
  });
  struct Job {
    std::size_t set, plan;
  };
  std::vector<Job> jobs;
  for (std::size_t plan : order) {
    for (std::size_t set = 0; set < parameter_sets.size(); ++set) jobs.push_back({set, plan});
  }
  std::vector<std::shared_ptr<const RunResult>> results(parameter_sets.size() * plans);
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    while (true) {
      const std::size_t i = next.fetch_add(1);
      if (i >= jobs.size()) return;
      const Job& job = jobs[i];
      results[job.set * plans + job.plan] =
          std::make_shared<const RunResult>(run(plans_[job.plan], parameter_sets[job.set]));
    }
  };
  const auto thread_count =
      static_cast<unsigned>(std::min<std::size_t>(threads_, std::max<std::size_t>(jobs.size(), 1)));
  if (thread_count <= 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    for (unsigned t = 0; t < thread_count; ++t) pool.emplace_back(worker);
    for (auto& thread : pool) thread.join();
  }

  std::vector<Evaluation> evaluations(parameter_sets.size());
  for (std::size_t set = 0; set < parameter_sets.size(); ++set) {
    Evaluation& evaluation = evaluations[set];
    evaluation.values = parameter_sets[set];
    std::vector<std::shared_ptr<const RunResult>> runs(results.begin() + set * plans,
                                                       results.begin() + (set + 1) * plans);
    for (const auto& run : runs) evaluation.seconds += run->seconds;
    score(evaluation, runs);
    if (keep_runs) {
      evaluation.runs.assign(spec_.targets.size(), {});
      for (std::size_t t = 0; t < spec_.targets.size(); ++t) {
        for (std::size_t plan : plan_of_[t]) evaluation.runs[t].push_back(runs[plan]);
      }
    }
  }
  for (std::size_t plan = 0; plan < plans; ++plan) {
    double total = 0.0;
    for (std::size_t set = 0; set < parameter_sets.size(); ++set)
      total += results[set * plans + plan]->seconds;
    last_seconds_[plan] =
        total / static_cast<double>(std::max<std::size_t>(parameter_sets.size(), 1));
  }
  return evaluations;
}

}  // namespace liquefy::calibrate
