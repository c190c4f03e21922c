#include "calibrate/calibration.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>
#include <unistd.h>
#include <nlohmann/json.hpp>
#include <nlopt.hpp>

#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "core/cancel.hpp"
#include "core/error.hpp"
#include "core/progress.hpp"
#include "io/check.hpp"
#include "io/csv.hpp"

namespace liquefy::calibrate {
namespace fs = std::filesystem;
namespace {

std::string number(double value) {
  return fmt::format("{:.17g}", value);
}

nlohmann::json optional_json(const std::optional<double>& value) {
  return value && std::isfinite(*value) ? nlohmann::json(*value) : nlohmann::json(nullptr);
}

nlohmann::json finite_json(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

/// One column per member: what entered its residual (metric), or its RMS (curve).
std::vector<std::string> member_columns(const Spec& spec) {
  std::vector<std::string> columns;
  for (std::size_t t = 0; t < spec.targets.size(); ++t) {
    for (std::size_t j = 0; j < spec.targets[t].members.size(); ++j) {
      columns.push_back(fmt::format("target_{}_{}", t, j));
    }
  }
  return columns;
}

/// evaluations.csv: one row per completed evaluation, appended and synced as it completes.
/// Its first line holds the calibration's fingerprint, so a folder is only resumed by the
/// same calibration (same targets, parameter keys and build).
class EvaluationLog {
 public:
  struct Row {
    double objective;
    bool failed;
    std::vector<double> member_values;
  };

  EvaluationLog(const Spec& spec, const fs::path& path) : spec_(spec), path_(path) {
    header_ = {"evaluation", "phase"};
    for (const Parameter& p : spec.parameters) header_.push_back(p.key);
    header_.insert(header_.end(), {"objective", "failed", "seconds"});
    for (const auto& c : member_columns(spec)) header_.push_back(c);
    std::error_code ec;
    // An empty file is one created by a run stopped before its header was written.
    if (fs::exists(path, ec) && fs::file_size(path, ec) == 0) fs::remove(path, ec);
    if (fs::exists(path, ec)) load();
    file_ = std::fopen(path.string().c_str(), "a");
    if (file_ == nullptr) {
      throw Error(ErrorKind::io, "cannot write evaluations.csv", {.file = path.string()});
    }
    if (rows_ == 0 && !loaded_) {
      std::string text = fmt::format("# liquefy calibrate, fingerprint {}\n", spec.fingerprint);
      text += fmt::format("{}\n", fmt::join(header_, ","));
      write(text);
    }
  }
  ~EvaluationLog() {
    if (file_ != nullptr) std::fclose(file_);
  }
  EvaluationLog(const EvaluationLog&) = delete;
  EvaluationLog& operator=(const EvaluationLog&) = delete;

  const Row* find(const std::vector<double>& values) const {
    const auto it = cache_.find(key(values));
    return it == cache_.end() ? nullptr : &it->second;
  }
  std::size_t rows() const { return rows_; }
  std::size_t loaded_rows() const { return loaded_rows_; }

  void append(int phase, const Evaluation& e) {
    std::vector<std::string> cells{fmt::format("{}", rows_), fmt::format("{}", phase)};
    for (double v : e.values) cells.push_back(number(v));
    cells.push_back(number(e.objective));
    cells.push_back(e.failed ? "1" : "0");
    cells.push_back(fmt::format("{:.3f}", e.seconds));
    Row row{e.objective, e.failed, {}};
    for (const auto& target : e.targets) {
      for (const auto& member : target) {
        cells.push_back(number(member.used));
        row.member_values.push_back(member.used);
      }
    }
    write(fmt::format("{}\n", fmt::join(cells, ",")));
    cache_.emplace(key(e.values), std::move(row));
    ++rows_;
  }

 private:
  static std::string key(const std::vector<double>& values) {
    std::string k;
    for (double v : values) k += number(v) + ",";
    return k;
  }

  void write(const std::string& text) {
    if (std::fputs(text.c_str(), file_) < 0 || std::fflush(file_) != 0) {
      throw Error(ErrorKind::io, "cannot write evaluations.csv", {.file = path_.string()});
    }
    ::fsync(::fileno(file_));
  }

  void load() {
    std::ifstream in(path_);
    std::string first;
    std::getline(in, first);
    const std::string expected =
        fmt::format("# liquefy calibrate, fingerprint {}", spec_.fingerprint);
    if (first != expected) {
      throw input_error(
          "this folder's evaluations.csv belongs to another calibration (other targets, parameter "
          "keys or build); give another --out, or delete the file to start over",
          {.file = path_.string(), .key = "--out", .value = first});
    }
    // A line cut short by a crash has no newline: drop it, so appends start on a new line.
    std::ostringstream rest;
    rest << in.rdbuf();
    std::string text = rest.str();
    if (!text.empty() && text.back() != '\n') {
      text.erase(text.rfind('\n') == std::string::npos ? 0 : text.rfind('\n') + 1);
      std::ofstream rewrite(path_, std::ios::trunc);
      rewrite << first << '\n' << text;
    }
    loaded_ = true;
    const io::CsvColumns table = io::read_csv(path_);
    if (table.names != header_) {
      throw input_error("this folder's evaluations.csv has other columns than this calibration",
                        {.file = path_.string(), .key = "--out"});
    }
    const std::size_t n = table.rows();
    for (std::size_t r = 0; r < n; ++r) {
      std::vector<double> values;
      for (const Parameter& p : spec_.parameters) values.push_back(table.columns.at(p.key)[r]);
      Row row{table.columns.at("objective")[r], table.columns.at("failed")[r] != 0.0, {}};
      for (const auto& c : member_columns(spec_))
        row.member_values.push_back(table.columns.at(c)[r]);
      cache_.emplace(key(values), std::move(row));
    }
    rows_ = loaded_rows_ = n;
  }

  const Spec& spec_;
  fs::path path_;
  std::vector<std::string> header_;
  std::map<std::string, Row> cache_;
  std::FILE* file_ = nullptr;
  std::size_t rows_ = 0;
  std::size_t loaded_rows_ = 0;
  bool loaded_ = false;
};

/// Evaluations the optimizer asks for, answered from the log or computed (and logged).
class Objective {
 public:
  Objective(const Spec& spec, Evaluator& evaluator, EvaluationLog& log, bool quiet)
      : spec_(spec),
        evaluator_(evaluator),
        log_(log),
        quiet_(quiet),
        start_time_(std::chrono::steady_clock::now()) {}

  std::vector<double> values_of(const std::vector<double>& u) const {
    std::vector<double> values;
    for (std::size_t i = 0; i < u.size(); ++i) values.push_back(spec_.parameters[i].to_value(u[i]));
    return values;
  }

  /// The objective at u (phase 0: the search). Throws nlopt::forced_stop when cancelled.
  double operator()(const std::vector<double>& u) {
    const std::vector<double> values = values_of(u);
    ++asked_;
    double objective = 0.0;
    bool cached = false;
    if (const auto* row = log_.find(values)) {
      objective = row->objective;
      cached = true;
      ++cached_;
    } else {
      Evaluation e = std::move(evaluator_.evaluate({values}).front());
      if (e.cancelled || cancel::requested()) {
        cancelled_ = true;
        throw nlopt::forced_stop();
      }
      log_.append(0, e);
      objective = e.objective;
      computed_seconds_ += e.seconds;
      ++computed_;
    }
    // The first evaluation, or a finite one strictly better (a NaN never replaces a point).
    if (best_values_.empty() || (std::isfinite(objective) && !(objective >= best_objective_))) {
      best_objective_ = objective;
      best_values_ = values;
    }
    report(values, objective, cached);
    if (cancel::requested()) {
      cancelled_ = true;
      throw nlopt::forced_stop();
    }
    return objective;
  }

  int asked() const { return asked_; }
  int cached() const { return cached_; }
  bool cancelled() const { return cancelled_; }
  const std::vector<double>& best_values() const { return best_values_; }
  double best_objective() const { return best_objective_; }

 private:
  void report(const std::vector<double>& values, double objective, bool cached) const {
    if (quiet_) return;
    std::string parameters;
    for (std::size_t i = 0; i < values.size(); ++i) {
      parameters += fmt::format(" {}={:.5g}", spec_.parameters[i].key, values[i]);
    }
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time_).count();
    std::string eta;
    if (computed_ > 0) {
      const double per = elapsed / computed_;
      eta =
          fmt::format(", ETA ≤ {}",
                      format_duration(per * std::max(0, spec_.settings.max_evaluations - asked_)));
    }
    fmt::print("[{}/{}] objective {:.6g}{}  best {:.6g} |{}{}\n", asked_,
               spec_.settings.max_evaluations, objective, cached ? " (from evaluations.csv)" : "",
               best_objective_, parameters, eta);
    std::fflush(stdout);
  }

  const Spec& spec_;
  Evaluator& evaluator_;
  EvaluationLog& log_;
  bool quiet_;
  std::chrono::steady_clock::time_point start_time_;
  int asked_ = 0, cached_ = 0, computed_ = 0;
  double computed_seconds_ = 0.0;
  bool cancelled_ = false;
  double best_objective_ = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> best_values_;
};

const char* termination_text(nlopt::result result) {
  switch (result) {
    case nlopt::SUCCESS:
      return "converged";
    case nlopt::STOPVAL_REACHED:
      return "objective reached its stop value";
    case nlopt::FTOL_REACHED:
      return "objective change below objective_tolerance";
    case nlopt::XTOL_REACHED:
      return "parameter change below x_tolerance";
    case nlopt::MAXEVAL_REACHED:
      return "max_evaluations reached";
    case nlopt::MAXTIME_REACHED:
      return "time limit reached";
    case nlopt::ROUNDOFF_LIMITED:
      return "round-off limited";
    case nlopt::FORCED_STOP:
      return "interrupted";
    default:
      return "failed";
  }
}

/// Residual components of an evaluation with their weights in the objective (for Jᵀ W J).
void residual_components(const Spec& spec, const Evaluation& e, std::vector<double>& residuals,
                         std::vector<double>& weights) {
  residuals.clear();
  weights.clear();
  for (std::size_t t = 0; t < spec.targets.size(); ++t) {
    const Target& target = spec.targets[t];
    double curve_weight = 1.0;
    if (target.curve) {
      double sum = 0.0;
      for (double w : target.curve->weights) sum += w;
      curve_weight = sum > 0.0 ? 1.0 / sum : 1.0;
    }
    for (const auto& member : e.targets[t]) {
      for (double r : member.residuals) {
        residuals.push_back(r);
        weights.push_back(target.weight * (target.curve ? curve_weight : 1.0));
      }
    }
  }
}

Sensitivity sensitivity_at(const Spec& spec, Evaluator& evaluator, EvaluationLog& log,
                           const Evaluation& best) {
  const std::size_t n = spec.parameters.size();
  const double h = spec.settings.sensitivity_step;
  std::vector<double> u_best;
  for (std::size_t i = 0; i < n; ++i) u_best.push_back(spec.parameters[i].to_unit(best.values[i]));
  std::vector<std::vector<double>> sets;
  std::vector<double> u_plus(n), u_minus(n);
  for (std::size_t i = 0; i < n; ++i) {
    u_plus[i] = std::min(1.0, u_best[i] + h);
    u_minus[i] = std::max(0.0, u_best[i] - h);
    for (double u : {u_plus[i], u_minus[i]}) {
      std::vector<double> values = best.values;
      values[i] = u == u_best[i] ? best.values[i] : spec.parameters[i].to_value(u);
      sets.push_back(values);
    }
  }
  std::vector<Evaluation> evaluations = evaluator.evaluate(sets);
  for (const auto& e : evaluations) {
    if (e.cancelled) throw Error(ErrorKind::numerical, "interrupted during the sensitivity runs");
    if (log.find(e.values) == nullptr) log.append(1, e);
  }

  std::vector<double> r0, w0;
  residual_components(spec, best, r0, w0);
  Eigen::MatrixXd J(static_cast<Eigen::Index>(r0.size()), static_cast<Eigen::Index>(n));
  Sensitivity s;
  std::vector<double> best_used;
  for (const auto& target : best.targets)
    for (const auto& member : target) best_used.push_back(member.used);
  s.derivatives.assign(best_used.size(), std::vector<double>(n, 0.0));
  s.elasticities.assign(best_used.size(), std::vector<double>(n, kNaN));
  for (std::size_t i = 0; i < n; ++i) {
    const Evaluation& plus = evaluations[2 * i];
    const Evaluation& minus = evaluations[2 * i + 1];
    const double du = u_plus[i] - u_minus[i];
    const double dtheta = plus.values[i] - minus.values[i];
    std::vector<double> rp, rm, wp, wm;
    residual_components(spec, plus, rp, wp);
    residual_components(spec, minus, rm, wm);
    for (std::size_t j = 0; j < r0.size(); ++j) {
      const double dr = j < rp.size() && j < rm.size() ? rp[j] - rm[j] : 0.0;
      J(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(i)) = du > 0.0 ? dr / du : 0.0;
    }
    std::size_t m = 0;
    for (std::size_t t = 0; t < spec.targets.size(); ++t) {
      for (std::size_t j = 0; j < spec.targets[t].members.size(); ++j, ++m) {
        const double vp = plus.targets[t][j].used, vm = minus.targets[t][j].used;
        const double d = dtheta != 0.0 ? (vp - vm) / dtheta : 0.0;
        s.derivatives[m][i] = d;
        if (std::abs(best_used[m]) > 0.0 && std::isfinite(d)) {
          s.elasticities[m][i] = d * best.values[i] / best_used[m];
        }
      }
    }
  }
  // With the tolerances read as one standard deviation of the targets, the estimates'
  // covariance in u is (Jᵀ W J)⁻¹ (Gauss–Newton).
  Eigen::VectorXd W(static_cast<Eigen::Index>(w0.size()));
  for (std::size_t j = 0; j < w0.size(); ++j) W(static_cast<Eigen::Index>(j)) = w0[j];
  const Eigen::MatrixXd JtWJ = J.transpose() * W.asDiagonal() * J;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(JtWJ);
  const double largest = eigen.eigenvalues().cwiseAbs().maxCoeff();
  const double smallest = eigen.eigenvalues().cwiseAbs().minCoeff();
  s.condition = smallest > 0.0 ? largest / smallest : std::numeric_limits<double>::infinity();
  s.identifiable = largest > 0.0 && smallest > 1e-10 * largest;
  s.standard_errors.assign(n, kNaN);
  s.correlation.assign(n, std::vector<double>(n, kNaN));
  if (s.identifiable) {
    const Eigen::MatrixXd C = JtWJ.inverse();
    for (std::size_t i = 0; i < n; ++i) {
      const auto ii = static_cast<Eigen::Index>(i);
      // dθ/du at the optimum, to turn σ_u into σ_θ.
      const Parameter& p = spec.parameters[i];
      const double dtheta_du =
          p.log ? best.values[i] * (std::log(p.max) - std::log(p.min)) : p.max - p.min;
      s.standard_errors[i] = std::sqrt(std::max(C(ii, ii), 0.0)) * dtheta_du;
      for (std::size_t k = 0; k < n; ++k) {
        const auto kk = static_cast<Eigen::Index>(k);
        s.correlation[i][k] = C(ii, kk) / std::sqrt(C(ii, ii) * C(kk, kk));
      }
    }
  }
  return s;
}

nlohmann::json member_json(const MemberResult& m) {
  return {{"value", optional_json(m.value)},
          {"smooth", optional_json(m.smooth)},
          {"used", finite_json(m.used)},
          {"reached", m.reached},
          {"note", m.note}};
}

/// [material] preset and switches of the first target's lab case: the base the fitted values
/// override.
std::vector<std::pair<std::string, std::string>> base_material(const Spec& spec) {
  std::vector<std::pair<std::string, std::string>> base;
  if (spec.targets.empty()) return base;
  toml::table table;
  try {
    table = toml::parse(spec.targets.front().case_text);
  } catch (const toml::parse_error&) {
    return base;
  }
  const toml::table* material = table["material"].as_table();
  if (material == nullptr) return base;
  for (const char* key : {"model", "preset", "sf", "overshooting"}) {
    const toml::node* node = material->get(key);
    if (node == nullptr) continue;
    if (const auto* text = node->as_string())
      base.emplace_back(key, fmt::format("\"{}\"", text->get()));
    if (const auto* flag = node->as_boolean())
      base.emplace_back(key, flag->get() ? "true" : "false");
  }
  return base;
}

std::string fragment_text(const Spec& spec, const CalibrationResult& result, bool preset_file) {
  std::map<std::string, std::vector<std::pair<std::string, double>>> tables;
  std::vector<std::string> other;
  for (std::size_t i = 0; i < spec.parameters.size(); ++i) {
    const std::string& key = spec.parameters[i].key;
    const std::string table = key.substr(0, key.find('.'));
    const std::string name = key.substr(key.find('.') + 1);
    if ((table == "material" || table == "integration" || table == "initial") &&
        name.find('.') == std::string::npos) {
      tables[table].emplace_back(name, result.best.values[i]);
    } else {
      other.push_back(fmt::format("{} = {}", key, result.best.values[i]));
    }
  }
  std::string text = fmt::format(
      "# Fitted by `liquefy calibrate {}`: objective {:.6g} (start {:.6g}) after {} "
      "evaluations ({}).\n",
      spec.case_file.filename().string(), result.best.objective, result.start.objective,
      result.evaluations, result.termination);
  if (preset_file) {
    text += fmt::format("[preset]\nname = \"{}\"\n", spec.settings.preset_name);
    for (const auto& [key, value] : base_material(spec)) {
      if (key == "preset") text += fmt::format("base = {}\n", value);
    }
    text += fmt::format("fitted_on = \"{}\"\n\n", spec.case_file.filename().string());
  }
  text += "[material]\n";
  for (const auto& [key, value] : base_material(spec)) text += fmt::format("{} = {}\n", key, value);
  for (const auto& [name, value] : tables["material"])
    text += fmt::format("{} = {}\n", name, value);
  for (const char* table : {"integration", "initial"}) {
    if (tables[table].empty()) continue;
    text += fmt::format("\n[{}]\n", table);
    for (const auto& [name, value] : tables[table]) text += fmt::format("{} = {}\n", name, value);
  }
  if (!other.empty()) {
    text += "\n# Fitted test keys (set them in the lab case):\n";
    for (const auto& line : other) text += "#   " + line + "\n";
  }
  return text;
}

void write_curves(const Spec& spec, const CalibrationResult& result, const fs::path& dir) {
  for (std::size_t t = 0; t < spec.targets.size(); ++t) {
    const Target& target = spec.targets[t];
    if (!target.curve) continue;
    const CurveData& curve = *target.curve;
    {
      io::CsvWriter data(dir / fmt::format("curve_{}_data.csv", t), {curve.x, curve.y, "weight"});
      for (std::size_t k = 0; k < curve.xs.size(); ++k)
        data.row({curve.xs[k], curve.ys[k], curve.weights[k]});
      data.finalize();
    }
    for (const auto& [name, evaluation] :
         {std::pair{"start", &result.start}, std::pair{"best", &result.best}}) {
      if (evaluation->runs.size() <= t || evaluation->runs[t].empty()) continue;
      const RunResult& run = *evaluation->runs[t].front();
      io::CsvWriter csv(dir / fmt::format("curve_{}_{}.csv", t, name), {curve.x, curve.y});
      const auto x = run.columns.find(curve.x), y = run.columns.find(curve.y);
      if (x != run.columns.end() && y != run.columns.end()) {
        for (std::size_t i = 0; i < x->second.size(); ++i) {
          if (curve.stage && run.row_stage[i] != *curve.stage) continue;
          csv.row({x->second[i], y->second[i]});
        }
      }
      csv.finalize();
    }
  }
}

void write_outputs(const Spec& spec, const CalibrationResult& result, const fs::path& dir) {
  nlohmann::json j;
  j["title"] = spec.title;
  j["algorithm"] = spec.settings.algorithm == Algorithm::bobyqa ? "bobyqa" : "nelder_mead";
  j["evaluations"] = result.evaluations;
  j["cached_evaluations"] = result.cached;
  j["termination"] = result.termination;
  j["cancelled"] = result.cancelled;
  j["objective"] = {{"start", finite_json(result.start.objective)},
                    {"best", finite_json(result.best.objective)}};
  j["fingerprint"] = spec.fingerprint;
  nlohmann::json parameters = nlohmann::json::array();
  for (std::size_t i = 0; i < spec.parameters.size(); ++i) {
    const Parameter& p = spec.parameters[i];
    const double u = p.to_unit(result.best.values[i]);
    nlohmann::json entry{{"key", p.key},
                         {"min", p.min},
                         {"max", p.max},
                         {"log", p.log},
                         {"start", p.start},
                         {"best", result.best.values[i]},
                         {"at_bound", u <= 1e-6 || u >= 1.0 - 1e-6}};
    if (result.sensitivity)
      entry["standard_error"] = finite_json(result.sensitivity->standard_errors[i]);
    parameters.push_back(entry);
  }
  j["parameters"] = parameters;

  io::CsvWriter fit(dir / "fit.csv",
                    {"target", "member", "sweep_value", "target_value", "tolerance", "start_value",
                     "best_value", "best_lab_value", "within_tolerance"});
  nlohmann::json targets = nlohmann::json::array();
  for (std::size_t t = 0; t < spec.targets.size(); ++t) {
    const Target& target = spec.targets[t];
    nlohmann::json members = nlohmann::json::array();
    for (std::size_t m = 0; m < target.members.size(); ++m) {
      const Member& member = target.members[m];
      const MemberResult& start = result.start.targets[t][m];
      const MemberResult& best = result.best.targets[t][m];
      const double tolerance = target.curve ? target.tolerance.value_or(target.rel_tolerance)
                                            : target.tolerance_for(member.target);
      const double deviation = target.curve ? best.used : best.used - member.target;
      const bool within = best.reached && std::abs(deviation) <= tolerance;
      members.push_back({{"label", member.label},
                         {"sweep_value", finite_json(member.sweep_value)},
                         {"target", finite_json(member.target)},
                         {"tolerance", tolerance},
                         {"start", member_json(start)},
                         {"best", member_json(best)},
                         {"within_tolerance", within}});
      fit.row({static_cast<double>(t), static_cast<double>(m), member.sweep_value, member.target,
               tolerance, start.used, best.used, best.value.value_or(kNaN), within ? 1.0 : 0.0});
    }
    targets.push_back({{"name", target.name},
                       {"metric", to_string(target.metric)},
                       {"level", finite_json(target.level)},
                       {"stage", target.stage},
                       {"quantity", target.quantity},
                       {"sweep_key", target.sweep_key},
                       {"weight", target.weight},
                       {"smooth", target.smooth},
                       {"members", members}});
  }
  fit.finalize();
  j["targets"] = targets;
  if (result.sensitivity) {
    const Sensitivity& s = *result.sensitivity;
    nlohmann::json rows = nlohmann::json::array();
    std::size_t m = 0;
    for (std::size_t t = 0; t < spec.targets.size(); ++t) {
      for (std::size_t k = 0; k < spec.targets[t].members.size(); ++k, ++m) {
        nlohmann::json elasticities = nlohmann::json::array();
        for (double e : s.elasticities[m]) elasticities.push_back(finite_json(e));
        rows.push_back({{"target", t},
                        {"member", k},
                        {"label", spec.targets[t].members[k].label},
                        {"derivatives", s.derivatives[m]},
                        {"elasticities", elasticities}});
      }
    }
    nlohmann::json correlation = nlohmann::json::array();
    for (const auto& row : s.correlation) {
      nlohmann::json r = nlohmann::json::array();
      for (double c : row) r.push_back(finite_json(c));
      correlation.push_back(r);
    }
    j["sensitivity"] = {{"step", spec.settings.sensitivity_step},
                        {"members", rows},
                        {"correlation", correlation},
                        {"condition", finite_json(s.condition)},
                        {"identifiable", s.identifiable}};
  }
  io::write_file_atomically(dir / "calibration.json", j.dump(2) + "\n");
  io::write_file_atomically(dir / "material.toml", fragment_text(spec, result, false));
  io::write_file_atomically(dir / (spec.settings.preset_name + ".preset.toml"),
                            fragment_text(spec, result, true));
  write_curves(spec, result, dir);
}

/// calibration.json of an interrupted run: the best point so far, and how to resume.
void write_interrupted(const Spec& spec, const CalibrationResult& result,
                       const std::vector<double>& best_values, double best_objective,
                       const fs::path& dir) {
  nlohmann::json j;
  j["title"] = spec.title;
  j["cancelled"] = true;
  j["termination"] = "interrupted";
  j["evaluations"] = result.evaluations;
  j["objective"] = {{"best_so_far", finite_json(best_objective)}};
  nlohmann::json parameters = nlohmann::json::array();
  for (std::size_t i = 0; i < spec.parameters.size(); ++i) {
    parameters.push_back({{"key", spec.parameters[i].key},
                          {"best_so_far", i < best_values.size() ? finite_json(best_values[i])
                                                                 : nlohmann::json(nullptr)}});
  }
  j["parameters"] = parameters;
  j["resume"] = "run the same case again with --out pointing at this folder";
  io::write_file_atomically(dir / "calibration.json", j.dump(2) + "\n");
}

void print_report(const Spec& spec, const CalibrationResult& result) {
  fmt::print(
      "\ncalibration: {} after {} evaluations ({} from evaluations.csv); objective {:.6g} "
      "(start {:.6g})\n",
      result.termination, result.evaluations, result.cached, result.best.objective,
      result.start.objective);
  for (std::size_t i = 0; i < spec.parameters.size(); ++i) {
    const Parameter& p = spec.parameters[i];
    std::string se;
    if (result.sensitivity && std::isfinite(result.sensitivity->standard_errors[i])) {
      se = fmt::format(" ± {:.3g}", result.sensitivity->standard_errors[i]);
    }
    fmt::print("  {} = {:.6g}{} (start {:.6g}, bounds [{:g}, {:g}]{})\n", p.key,
               result.best.values[i], se, p.start, p.min, p.max, p.log ? ", log" : "");
  }
  for (std::size_t t = 0; t < spec.targets.size(); ++t) {
    const Target& target = spec.targets[t];
    fmt::print("  target {} '{}' ({}):\n", t, target.name, to_string(target.metric));
    for (std::size_t m = 0; m < target.members.size(); ++m) {
      const MemberResult& best = result.best.targets[t][m];
      const std::string label = target.members[m].label.empty() ? "run" : target.members[m].label;
      if (target.curve) {
        fmt::print("    {}: RMS deviation {:.4g} (scaled units){}\n", label, best.used,
                   best.note.empty() ? "" : " — " + best.note);
        continue;
      }
      const double goal = target.members[m].target;
      fmt::print("    {}: {:.5g} against {:.5g} ({:+.1f} %){}\n", label, best.used, goal,
                 100.0 * (best.used - goal) / std::abs(goal),
                 best.note.empty() ? "" : " — " + best.note);
    }
  }
  if (result.sensitivity && spec.parameters.size() > 1) {
    const auto& c = result.sensitivity->correlation;
    fmt::print("  correlation of the estimates{}:\n",
               result.sensitivity->identifiable ? "" : " (not identifiable: Jᵀ W J is singular)");
    for (std::size_t i = 0; i < c.size(); ++i) {
      std::string row;
      for (double v : c[i]) row += fmt::format(" {:6.3f}", v);
      fmt::print("    {:<30}{}\n", spec.parameters[i].key, row);
    }
  }
  std::fflush(stdout);
}

}  // namespace

CalibrationResult run_calibration(const Spec& spec, const CalibrationOptions& options) {
  Evaluator evaluator(spec, spec.settings.threads);
  EvaluationLog log(spec, options.out_dir / "evaluations.csv");
  if (!options.quiet) {
    fmt::print(
        "calibrate: {} parameter(s), {} target(s), {} lab run(s) per evaluation on {} "
        "thread(s){}\n",
        spec.parameters.size(), spec.targets.size(), evaluator.runs_per_evaluation(),
        evaluator.threads(),
        log.loaded_rows() > 0
            ? fmt::format("; resuming: {} evaluations in evaluations.csv", log.loaded_rows())
            : std::string{});
  }
  Objective objective(spec, evaluator, log, options.quiet);
  const std::size_t n = spec.parameters.size();
  std::vector<double> u(n);
  for (std::size_t i = 0; i < n; ++i) u[i] = spec.parameters[i].to_unit(spec.parameters[i].start);

  nlopt::opt optimizer(
      spec.settings.algorithm == Algorithm::bobyqa ? nlopt::LN_BOBYQA : nlopt::LN_NELDERMEAD,
      static_cast<unsigned>(n));
  optimizer.set_lower_bounds(std::vector<double>(n, 0.0));
  optimizer.set_upper_bounds(std::vector<double>(n, 1.0));
  optimizer.set_maxeval(spec.settings.max_evaluations);
  optimizer.set_xtol_abs(spec.settings.x_tolerance);
  optimizer.set_ftol_rel(spec.settings.objective_tolerance);
  optimizer.set_initial_step(spec.settings.initial_step);
  optimizer.set_min_objective([](const std::vector<double>& x, std::vector<double>&,
                                 void* data) { return (*static_cast<Objective*>(data))(x); },
                              &objective);

  CalibrationResult result;
  double minimum = 0.0;
  nlopt::result status = nlopt::FAILURE;
  try {
    status = optimizer.optimize(u, minimum);
  } catch (const nlopt::forced_stop&) {
    status = nlopt::FORCED_STOP;
  } catch (const nlopt::roundoff_limited&) {
    status = nlopt::ROUNDOFF_LIMITED;
  } catch (const std::invalid_argument& e) {
    throw Error(ErrorKind::internal, fmt::format("NLopt rejected the problem: {}", e.what()));
  }
  result.evaluations = objective.asked();
  result.cached = objective.cached();
  result.cancelled = objective.cancelled() || cancel::requested();
  result.termination = termination_text(result.cancelled ? nlopt::FORCED_STOP : status);
  if (objective.best_values().empty()) {
    if (result.cancelled) {  // interrupted before the first evaluation finished
      write_interrupted(spec, result, {}, kNaN, options.out_dir);
      return result;
    }
    throw Error(ErrorKind::numerical, "the optimizer evaluated no point");
  }

  // The start and the optimum again, with their runs kept for the report and the figures. A
  // differing objective would mean a non-deterministic evaluation: say so.
  std::vector<double> start_values;
  for (const Parameter& p : spec.parameters) start_values.push_back(p.start);
  if (!result.cancelled) {
    auto finals = evaluator.evaluate({start_values, objective.best_values()}, true);
    result.start = std::move(finals[0]);
    result.best = std::move(finals[1]);
    result.cancelled = result.start.cancelled || result.best.cancelled || cancel::requested();
    if (!result.cancelled && result.best.objective != objective.best_objective()) {
      fmt::print(stderr,
                 "warning: the optimum's objective is {:.17g} on re-evaluation, {:.17g} in the "
                 "search: an evaluation is not deterministic\n",
                 result.best.objective, objective.best_objective());
    }
  }
  if (result.cancelled) {
    result.termination = "interrupted";
    write_interrupted(spec, result, objective.best_values(), objective.best_objective(),
                      options.out_dir);
    return result;  // evaluations.csv holds every completed evaluation: rerun to resume
  }
  if (spec.settings.sensitivity) {
    result.sensitivity = sensitivity_at(spec, evaluator, log, result.best);
    if (cancel::requested()) {
      result.cancelled = true;
      result.termination = "interrupted";
      write_interrupted(spec, result, result.best.values, result.best.objective, options.out_dir);
      return result;
    }
  }
  write_outputs(spec, result, options.out_dir);
  if (!options.quiet) print_report(spec, result);
  return result;
}

}  // namespace liquefy::calibrate
