#include "calibrate/spec.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "core/error.hpp"
#include "io/check.hpp"
#include "lab/case.hpp"
#include "lab/output.hpp"
#include "lab/sweep.hpp"
#include "liquefy/version.hpp"

namespace liquefy::calibrate {
namespace {

double number_of(const std::string& literal_text) {
  char* end = nullptr;
  const double v = std::strtod(literal_text.c_str(), &end);
  return end != literal_text.c_str() && *end == '\0' ? v : kNaN;
}

Error keyed(io::TableReader& table, const std::string& key, const std::string& message,
            const std::string& allowed = {}) {
  ErrorContext context = table.context(key);
  if (!allowed.empty()) context.allowed = allowed;
  return input_error(message, context);
}

/// FNV-1a, 64 bit: a fingerprint, not a cryptographic hash.
struct Fingerprint {
  std::uint64_t hash = 1469598103934665603ULL;
  void add(const std::string& text) {
    for (unsigned char c : text) {
      hash ^= c;
      hash *= 1099511628211ULL;
    }
    hash ^= 0xff;
    hash *= 1099511628211ULL;
  }
  void add(double value) { add(fmt::format("{:.17g}", value)); }
  std::string hex() const { return fmt::format("{:016x}", hash); }
};

const std::map<std::string, Metric>& metric_names() {
  static const std::map<std::string, Metric> names{
      {"cycles_to_amplitude", Metric::cycles_to_amplitude},
      {"cycles_to_double_amplitude", Metric::cycles_to_double_amplitude},
      {"cycles_to_initial_liquefaction", Metric::cycles_to_initial_liquefaction},
      {"cycles_to_l", Metric::cycles_to_l},
      {"gamma_sf_at_l", Metric::gamma_sf_at_l},
      {"cycles_to_gamma_sf", Metric::cycles_to_gamma_sf},
      {"final_l", Metric::final_l},
      {"quantity", Metric::quantity},
      {"curve", Metric::curve}};
  return names;
}

/// The metric's argument key ("amplitude", "l", "gamma_sf"), or "" when it has none.
std::string level_key(Metric metric) {
  switch (metric) {
    case Metric::cycles_to_amplitude:
    case Metric::cycles_to_double_amplitude:
      return "amplitude";
    case Metric::cycles_to_l:
    case Metric::gamma_sf_at_l:
      return "l";
    case Metric::cycles_to_gamma_sf:
      return "gamma_sf";
    default:
      return {};
  }
}

std::string read_text_file(const std::filesystem::path& path, const ErrorContext& context) {
  std::ifstream in(path);
  if (!in) {
    ErrorContext c = context;
    c.value = path.string();
    c.allowed = "a readable lab case file";
    throw input_error("cannot read the target's case file", c);
  }
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/// The lab case of a target: `case = "file.toml"` (relative to the calibration file) or an
/// inline [target.case] table.
void read_target_case(io::TableReader& table, const toml::table* raw, const std::string& file,
                      Target& target) {
  const bool inline_case =
      table.has("case") && raw != nullptr && raw->get("case") && raw->get("case")->is_table();
  if (inline_case) {
    auto sub = table.optional_table("case");
    sub->accept_all();  // read as a lab case below, where unknown keys are reported
    std::ostringstream text;
    text << toml::toml_formatter(*raw->get("case")->as_table());
    target.case_text = text.str();
    target.case_name = fmt::format("{} [{}.case]", file, target.key);
    return;
  }
  const std::filesystem::path path = table.path("case");
  if (path.empty()) return;  // missing: reported by finish()
  target.case_text = read_text_file(path, table.context("case"));
  target.case_name = path.string();
}

/// Members: the target's own `sweep = { key = [values] }` (cartesian, first key slowest), else
/// the lab case's [sweep], else one run.
std::vector<lab::SweepAxis> read_axes(io::TableReader& table, const toml::table* raw,
                                      Target& target) {
  if (auto sweep = table.optional_table("sweep")) {
    return lab::read_sweep_axes(*sweep, raw ? raw->get_as<toml::table>("sweep") : nullptr,
                                "target's sweep");
  }
  io::CaseFile lab_file = io::CaseFile::parse(target.case_text, target.case_name, {});
  return lab::read_sweep(lab_file);
}

CurveData read_curve(io::TableReader& table) {
  CurveData curve;
  curve.file = table.path("data");
  curve.x = table.string("x");
  curve.y = table.string("y");
  const std::string data_x = table.string("data_x", curve.x);
  const std::string data_y = table.string("data_y", curve.y);
  const std::string weight_column = table.string("weight_column", "");
  curve.nearest = table.choice("match", {"interpolate", "nearest"}, "interpolate") == "nearest";
  if (table.has("curve_stage")) {
    curve.stage = static_cast<int>(table.integer("curve_stage", 0, 1000));
  }
  if (curve.file.empty() || curve.x.empty() || curve.y.empty()) return curve;
  const auto& names = lab::results_columns();
  for (const auto& [key, column] : {std::pair{"x", curve.x}, std::pair{"y", curve.y}}) {
    if (std::find(names.begin(), names.end(), column) == names.end()) {
      const std::string hint = io::closest_match(column, names);
      throw keyed(table, key,
                  hint.empty()
                      ? fmt::format("no results column '{}'", column)
                      : fmt::format("no results column '{}' (did you mean '{}'?)", column, hint),
                  "a results.csv column (docs/lab.md)");
    }
  }
  const io::CsvColumns data = io::read_csv(curve.file);
  curve.xs = data.at(data_x);
  curve.ys = data.at(data_y);
  curve.weights =
      weight_column.empty() ? std::vector<double>(curve.xs.size(), 1.0) : data.at(weight_column);
  if (curve.xs.size() < 2) {
    throw keyed(table, "data", "a curve target needs at least two data points");
  }
  auto range_of = [](const std::vector<double>& v) {
    const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
    return *hi - *lo;
  };
  const double x_range = range_of(curve.xs), y_range = range_of(curve.ys);
  curve.x_scale = table.real("x_scale", io::Range::positive(), x_range > 0 ? x_range : 1.0);
  curve.y_scale = table.real("y_scale", io::Range::positive(), y_range > 0 ? y_range : 1.0);
  for (double w : curve.weights) {
    if (!(w >= 0.0) || !std::isfinite(w)) {
      throw keyed(table, "weight_column", "curve weights must be finite and non-negative");
    }
  }
  return curve;
}

/// `data = "file.csv"` with `data_x` (values of `sweep_key`) and `data_y` (targets): a curve
/// of laboratory points such as CSR–N, one member per row.
std::vector<Member> members_from_data(io::TableReader& table) {
  const std::filesystem::path file = table.path("data");
  const std::string sweep_key = table.string("sweep_key");
  const std::string data_x = table.string("data_x");
  const std::string data_y = table.string("data_y");
  std::vector<Member> members;
  if (file.empty() || sweep_key.empty() || data_x.empty() || data_y.empty()) return members;
  const io::CsvColumns data = io::read_csv(file);
  const auto& xs = data.at(data_x);
  const auto& ys = data.at(data_y);
  for (std::size_t i = 0; i < xs.size(); ++i) {
    Member m;
    m.overrides = {override_text(sweep_key, xs[i])};
    m.label = fmt::format("{}={:g}", sweep_key, xs[i]);
    m.sweep_value = xs[i];
    m.target = ys[i];
    members.push_back(std::move(m));
  }
  return members;
}

Target read_target(io::TableReader table, const toml::table* raw, std::size_t index,
                   const std::string& file) {
  Target target;
  target.key = fmt::format("target.{}", index);
  target.name = table.string("name", target.key);
  read_target_case(table, raw, file, target);
  target.overrides = table.strings("set", {});
  std::vector<std::string> metric_list;
  for (const auto& [name, metric] : metric_names()) metric_list.push_back(name);
  target.metric = metric_names().at(table.choice("metric", metric_list, "cycles_to_amplitude"));
  target.weight = table.real("weight", io::Range::non_negative(), 1.0);
  target.smooth = table.boolean("smooth", true);
  if (auto tol = table.optional_real("tolerance", io::Range::positive())) target.tolerance = *tol;
  target.rel_tolerance = table.real("rel_tolerance", io::Range::positive(), 0.1);
  target.last_stage = !table.has("stage") && target.metric == Metric::final_l;
  target.stage = static_cast<int>(table.integer("stage", 0, 1000, 0));
  const std::string level = level_key(target.metric);
  if (!level.empty()) {
    const double fallback =
        target.metric == Metric::gamma_sf_at_l || target.metric == Metric::cycles_to_l ? 0.6
        : target.metric == Metric::cycles_to_gamma_sf                                  ? 0.06
                                                                                       : 0.03;
    target.level = table.real(level, io::Range::positive(), fallback);
  }
  if (target.metric == Metric::quantity) target.quantity = table.string("quantity");
  if (target.case_text.empty()) return target;  // finish() reports the missing case

  if (target.metric == Metric::curve) {
    target.curve = read_curve(table);
    target.members = {Member{}};
    return target;
  }
  if (table.has("data")) {
    target.members = members_from_data(table);
    target.sweep_key = table.string("sweep_key");
    if (target.members.empty() && table.has("sweep_key")) {
      throw keyed(table, "data", "the data file has no rows");
    }
    return target;
  }
  const std::vector<lab::SweepAxis> axes = read_axes(table, raw, target);
  const auto overrides = lab::sweep_members(axes);
  for (const auto& member_overrides : overrides) {
    Member m;
    m.overrides = member_overrides;
    std::string label;
    for (const auto& o : member_overrides) label += (label.empty() ? "" : " ") + o;
    m.label = label;
    if (!member_overrides.empty()) {
      const std::string& first = member_overrides.front();
      m.sweep_value = number_of(first.substr(first.find('=') + 1));
    }
    target.members.push_back(std::move(m));
  }
  if (!axes.empty()) target.sweep_key = axes.front().key;
  if (table.has("values")) {
    const auto values = table.reals("values", io::Range::any());
    if (values.size() != target.members.size()) {
      throw keyed(table, "values",
                  fmt::format("{} target values for {} runs (the sweep's members)", values.size(),
                              target.members.size()),
                  fmt::format("{} values", target.members.size()));
    }
    for (std::size_t i = 0; i < values.size(); ++i) target.members[i].target = values[i];
  } else {
    const double value = table.real("value", io::Range::any());
    if (target.members.size() != 1) {
      throw keyed(table, "value",
                  fmt::format("the target has {} runs (a sweep): give `values`, one per run",
                              target.members.size()),
                  "values = [...]");
    }
    target.members[0].target = value;
  }
  for (const Member& m : target.members) {
    if (std::isfinite(m.target) && !target.tolerance && !(std::abs(m.target) > 0.0)) {
      throw keyed(table, "tolerance",
                  "a target value of 0 needs an absolute `tolerance` (rel_tolerance scales with "
                  "the target)");
    }
  }
  return target;
}

Parameter read_parameter(io::TableReader table) {
  Parameter p;
  p.key = table.string("key");
  p.log = table.boolean("log", false);
  p.min = table.real("min", io::Range::any());
  p.max = table.real("max", io::Range::any());
  if (!(p.max > p.min)) {
    throw keyed(table, "max", "the upper bound must exceed the lower bound",
                fmt::format("> min = {}", p.min));
  }
  if (p.log && !(p.min > 0.0)) {
    throw keyed(table, "min", "a log-scale parameter needs a positive lower bound", "> 0");
  }
  const double middle = p.log ? std::sqrt(p.min * p.max) : 0.5 * (p.min + p.max);
  p.start = table.real("start", io::Range::closed(p.min, p.max), middle);
  if (p.key.empty()) return p;
  if (p.key.find('.') == std::string::npos) {
    throw keyed(table, "key", "a parameter key is a dotted lab case key",
                "e.g. material.x, integration.low_stress_ratio, initial.void_ratio, stage.0.csr");
  }
  return p;
}

bool preset_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.';
}

/// The default preset name: the case file's stem with every character a file name should not
/// carry replaced by '-' (a stem such as "E from q at 0.1 %" must not make an error of a key
/// the user never wrote).
std::string default_preset_name(const std::string& stem) {
  std::string name;
  for (char c : stem) {
    if (preset_char(c)) {
      name += c;
    } else if (!name.empty() && name.back() != '-') {
      name += '-';
    }
  }
  while (!name.empty() && name.back() == '-') name.pop_back();
  return name.empty() ? "calibration" : name;
}

Settings read_settings(io::TableReader& root, const io::CaseFile& file) {
  Settings s;
  s.preset_name = default_preset_name(file.name());
  auto table = root.optional_table("calibration");
  if (!table) return s;
  s.algorithm = table->choice("algorithm", {"bobyqa", "nelder_mead"}, "bobyqa") == "nelder_mead"
                    ? Algorithm::nelder_mead
                    : Algorithm::bobyqa;
  s.max_evaluations = static_cast<int>(table->integer("max_evaluations", 1, 1000000, 100));
  s.x_tolerance = table->real("x_tolerance", io::Range::positive(), s.x_tolerance);
  s.objective_tolerance =
      table->real("objective_tolerance", io::Range::non_negative(), s.objective_tolerance);
  s.initial_step = table->real("initial_step", io::Range::open(0.0, 1.0), s.initial_step);
  s.threads = static_cast<unsigned>(table->integer("threads", 0, 4096, 0));
  const bool preset_given = table->has("preset");
  s.preset_name = table->string("preset", s.preset_name);
  s.lab_set = table->strings("lab_set", {});
  s.sensitivity = table->boolean("sensitivity", true);
  s.sensitivity_step =
      table->real("sensitivity_step", io::Range::open(0.0, 0.5), s.sensitivity_step);
  s.missing_penalty = table->real("missing_penalty", io::Range::positive(), s.missing_penalty);
  const bool name_ok = !s.preset_name.empty() &&
                       std::all_of(s.preset_name.begin(), s.preset_name.end(), preset_char);
  if (preset_given && !name_ok) {
    throw keyed(*table, "preset", "a preset name is a file name",
                "letters, digits, '-', '_' and '.'");
  }
  table->finish();
  return s;
}

/// Reads one member as the lab reads it, with the parameters at their start values: a key no
/// lab case accepts, a value out of its range or a bad stage is reported now, naming the
/// parameter or the target.
void validate_member(const Spec& spec, const Target& target, const Member& member,
                     io::TableReader& target_table) {
  std::vector<std::string> overrides;
  for (const Parameter& p : spec.parameters) overrides.push_back(override_text(p.key, p.start));
  overrides.insert(overrides.end(), spec.settings.lab_set.begin(), spec.settings.lab_set.end());
  overrides.insert(overrides.end(), target.overrides.begin(), target.overrides.end());
  overrides.insert(overrides.end(), member.overrides.begin(), member.overrides.end());
  try {
    io::CaseFile lab_file = io::CaseFile::parse(target.case_text, target.case_name, overrides);
    auto root = lab_file.root();
    const lab::LabCase lab_case = lab::read_lab_case(root);
    // What a lab example carries besides the test: the runner's and the sweep's tables.
    (void)root.string("command", "lab");
    if (auto reduced = root.optional_table("reduced")) reduced->accept_all();
    for (auto& check : root.tables("check")) check.accept_all();
    root.finish();
    const int stages = static_cast<int>(lab_case.test.stages.size());
    if (target.stage >= stages) {
      throw keyed(target_table, "stage",
                  fmt::format("the target's lab case has {} stage(s)", stages),
                  fmt::format("[0, {}]", stages - 1));
    }
  } catch (const Error& e) {
    if (e.kind() != ErrorKind::input) throw;
    // A parameter's own key: name the [[parameter]] entry.
    for (std::size_t k = 0; k < spec.parameters.size(); ++k) {
      const std::string& key = spec.parameters[k].key;
      if (e.context().key == key ||
          e.message().find("'" + key.substr(key.rfind('.') + 1) + "'") != std::string::npos) {
        ErrorContext c{.file = spec.case_file.string(),
                       .key = fmt::format("parameter.{}.key", k),
                       .value = key,
                       .allowed = "a numeric key the target lab cases accept"};
        throw input_error(fmt::format("{} ({}{}): {}", target.key, target.name,
                                      member.label.empty() ? "" : ", " + member.label, e.what()),
                          c);
      }
    }
    ErrorContext c = target_table.context("case");
    throw input_error(fmt::format("{} ('{}'{}): {}", target.key, target.name,
                                  member.label.empty() ? "" : ", " + member.label, e.what()),
                      c);
  }
}

}  // namespace

double Parameter::to_value(double u) const {
  const double clamped = std::clamp(u, 0.0, 1.0);
  if (log) return std::exp(std::log(min) + clamped * (std::log(max) - std::log(min)));
  return min + clamped * (max - min);
}

double Parameter::to_unit(double value) const {
  if (log) return (std::log(value) - std::log(min)) / (std::log(max) - std::log(min));
  return (value - min) / (max - min);
}

const char* to_string(Metric metric) {
  for (const auto& [name, m] : metric_names()) {
    if (m == metric) return name.c_str();
  }
  return "?";
}

double Target::tolerance_for(double target) const {
  if (tolerance) return *tolerance;
  return rel_tolerance * std::abs(target);
}

std::string override_text(const std::string& key, double value) {
  return fmt::format("{}={:.17g}", key, value);
}

Spec read_spec(io::CaseFile& file) {
  Spec spec;
  spec.case_file = file.file();
  auto root = file.root();
  spec.title = root.string("title", "");
  spec.settings = read_settings(root, file);

  for (auto& table : root.tables("parameter", true)) {
    spec.parameters.push_back(read_parameter(table));
    table.finish();
  }
  std::set<std::string> keys;
  for (std::size_t k = 0; k < spec.parameters.size(); ++k) {
    if (!keys.insert(spec.parameters[k].key).second) {
      throw input_error("a parameter is listed twice", {.file = spec.case_file.string(),
                                                        .key = fmt::format("parameter.{}.key", k),
                                                        .value = spec.parameters[k].key});
    }
  }

  const toml::table parsed = toml::parse(file.toml_text(), file.file().string());
  const toml::array* raw_targets = parsed["target"].as_array();
  auto target_tables = root.tables("target", true);
  for (std::size_t k = 0; k < target_tables.size(); ++k) {
    const toml::table* raw = raw_targets != nullptr && k < raw_targets->size()
                                 ? raw_targets->get(k)->as_table()
                                 : nullptr;
    spec.targets.push_back(read_target(target_tables[k], raw, k, file.file().string()));
    target_tables[k].finish();
  }
  root.finish();  // missing keys of any table are reported before the lab cases are read

  for (std::size_t k = 0; k < spec.targets.size(); ++k) {
    const Target& target = spec.targets[k];
    for (const Member& member : target.members) {
      validate_member(spec, target, member, target_tables[k]);
    }
  }

  Fingerprint fp;
  fp.add(kGitHash);
  fp.add(spec.settings.missing_penalty);
  for (const auto& o : spec.settings.lab_set) fp.add(o);
  for (const Parameter& p : spec.parameters) fp.add(p.key);
  for (const Target& t : spec.targets) {
    fp.add(t.case_text);
    for (const auto& o : t.overrides) fp.add(o);
    fp.add(to_string(t.metric));
    fp.add(t.level);
    fp.add(static_cast<double>(t.stage));
    fp.add(t.last_stage ? "last" : "");
    fp.add(t.quantity);
    fp.add(t.smooth ? "smooth" : "");
    fp.add(t.tolerance ? *t.tolerance : -1.0);
    fp.add(t.rel_tolerance);
    fp.add(t.weight);
    for (const Member& m : t.members) {
      for (const auto& o : m.overrides) fp.add(o);
      fp.add(m.target);
    }
    if (t.curve) {
      fp.add(t.curve->x);
      fp.add(t.curve->y);
      fp.add(t.curve->nearest ? "nearest" : "interpolate");
      fp.add(t.curve->x_scale);
      fp.add(t.curve->y_scale);
      fp.add(t.curve->stage ? static_cast<double>(*t.curve->stage) : -1.0);
      for (std::size_t i = 0; i < t.curve->xs.size(); ++i) {
        fp.add(t.curve->xs[i]);
        fp.add(t.curve->ys[i]);
        fp.add(t.curve->weights[i]);
      }
    }
  }
  spec.fingerprint = fp.hex();
  return spec;
}

}  // namespace liquefy::calibrate
