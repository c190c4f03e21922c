#include "io/check.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <string_view>

#include "core/error.hpp"

namespace liquefy::io {

namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  const auto e = s.find_last_not_of(" \t\r");
  return b == std::string::npos ? std::string{} : s.substr(b, e - b + 1);
}

std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    out.push_back(
        trim(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

std::string g(double x) {
  return fmt::format("{:.6g}", x);
}

CheckSpec read_one(TableReader& t) {
  CheckSpec c;
  c.name = t.string("name");
  const std::string kind = t.choice("kind", {"scalar", "curve"}, "scalar");
  c.full_only = t.boolean("full_only", false);
  const ErrorContext where = t.context("name");
  if (kind == "curve") {
    c.kind = CheckKind::curve;
    c.results = t.string("results", "results.csv");
    c.x = t.string("x");
    c.y = t.string("y");
    c.reference = t.path("reference");
    c.rel_tol = t.real("rel_tol", Range::positive());
    c.x_max = t.optional_real("x_max", Range::any());
    if (!c.reference.empty() && !std::filesystem::is_regular_file(c.reference)) {
      ErrorContext e = t.context("reference");
      e.allowed = "an existing CSV file, relative to the case file";
      throw input_error(fmt::format("reference file {} not found", c.reference.string()), e);
    }
    return c;
  }
  c.quantity = t.string("quantity");
  c.quantity_context = t.context("quantity");
  c.min = t.optional_real("min", Range::any());
  c.max = t.optional_real("max", Range::any());
  c.value = t.optional_real("value", Range::any());
  c.rel_tol = t.optional_real("rel_tol", Range::non_negative());
  c.abs_tol = t.optional_real("abs_tol", Range::non_negative());
  if (!c.min && !c.max && !c.value) {
    ErrorContext e = where;
    e.allowed = "min and/or max, or value with rel_tol and/or abs_tol";
    throw input_error("check states nothing to compare", e);
  }
  if (c.value && !c.rel_tol && !c.abs_tol) {
    ErrorContext e = t.context("value");
    e.allowed = "rel_tol and/or abs_tol next to value";
    throw input_error("closeness check needs a tolerance", e);
  }
  if (!c.value && (c.rel_tol || c.abs_tol)) {
    ErrorContext e = t.context(c.rel_tol ? "rel_tol" : "abs_tol");
    e.allowed = "a tolerance only together with value";
    throw input_error("tolerance without a value to compare to", e);
  }
  if (c.min && c.max && *c.min > *c.max) {
    ErrorContext e = t.context("max");
    e.allowed = fmt::format(">= min = {}", *c.min);
    throw input_error("max is below min", e);
  }
  return c;
}

CheckOutcome evaluate_scalar(const CheckSpec& c, const std::map<std::string, double>& quantities) {
  CheckOutcome o{.name = c.name};
  const auto it = quantities.find(c.quantity);
  if (it == quantities.end()) {
    o.detail = fmt::format("{}: not reached / not computed", c.quantity);
    return o;
  }
  const double a = it->second;
  o.measured = a;
  if (std::isnan(a)) {
    o.detail = fmt::format("{} = nan", c.quantity);
    return o;
  }
  std::vector<std::string> problems;
  std::vector<std::string> expectations;
  if (c.min) {
    expectations.push_back(fmt::format(">= {}", g(*c.min)));
    if (!(a >= *c.min)) problems.push_back(fmt::format("below min {}", g(*c.min)));
  }
  if (c.max) {
    expectations.push_back(fmt::format("<= {}", g(*c.max)));
    if (!(a <= *c.max)) problems.push_back(fmt::format("above max {}", g(*c.max)));
  }
  if (c.value) {
    const double tol = c.abs_tol.value_or(0.0) + c.rel_tol.value_or(0.0) * std::abs(*c.value);
    const double deviation = std::abs(a - *c.value);
    expectations.push_back(fmt::format("{} ± {}", g(*c.value), g(tol)));
    if (!(deviation <= tol)) {
      problems.push_back(fmt::format("off by {} (allowed {})", g(deviation), g(tol)));
    }
  }
  o.passed = problems.empty();
  std::string expected;
  for (std::size_t i = 0; i < expectations.size(); ++i) {
    expected += (i > 0 ? ", " : "") + expectations[i];
  }
  o.detail = fmt::format("{} = {}, expected {}", c.quantity, g(a), expected);
  for (const auto& p : problems) o.detail += "; " + p;
  return o;
}

/// Linear interpolation of y(x) on a non-decreasing x; nullopt outside the sampled range.
std::optional<double> interpolate(const std::vector<double>& x, const std::vector<double>& y,
                                  double at) {
  if (x.empty() || at < x.front() || at > x.back()) return std::nullopt;
  auto hi = std::lower_bound(x.begin(), x.end(), at);
  const std::size_t j = static_cast<std::size_t>(hi - x.begin());
  if (x[j] == at || j == 0) return y[j];
  const std::size_t i = j - 1;
  const double w = (at - x[i]) / (x[j] - x[i]);
  return y[i] + w * (y[j] - y[i]);
}

CheckOutcome evaluate_curve(const CheckSpec& c, const std::filesystem::path& out_dir) {
  CheckOutcome o{.name = c.name};
  CsvColumns result;
  CsvColumns reference;
  try {
    result = read_csv(out_dir / c.results);
    reference = read_csv(c.reference);
    // Copies: the result is cut and possibly mirrored below.
    std::vector<double> rx = result.at(c.x);
    std::vector<double> ry = result.at(c.y);
    const std::vector<double>& fx = reference.at(c.x);
    const std::vector<double>& fy = reference.at(c.y);

    // Direction of travel from the first change of x: an extension test or an unloading
    // branch runs towards negative x, and x_max is then the end value reached going down.
    double direction = 1.0;
    for (std::size_t i = 1; i < rx.size(); ++i) {
      if (rx[i] != rx[0]) {
        direction = rx[i] > rx[0] ? 1.0 : -1.0;
        break;
      }
    }
    const double x_limit = c.x_max.value_or(direction * std::numeric_limits<double>::infinity());
    const auto within = [&](double x) { return direction * x <= direction * x_limit; };
    // Keep the result up to and including the first row past x_max, which brackets it.
    std::size_t keep = 0;
    while (keep < rx.size() && within(rx[keep])) ++keep;
    if (keep < rx.size()) ++keep;
    rx.resize(keep);
    ry.resize(keep);
    if (rx.size() < 2) {
      o.detail = fmt::format("{} has fewer than 2 rows up to {} = {}", c.results, c.x, g(x_limit));
      return o;
    }
    // The abscissa must be monotonic over the compared part for y(x) to be a function.
    for (std::size_t i = 1; i < rx.size(); ++i) {
      if (direction * (rx[i] - rx[i - 1]) < 0) {
        o.detail =
            fmt::format("{} reverses at row {} ({} = {}); set x_max before the first reversal", c.x,
                        i + 1, c.x, g(rx[i]));
        return o;
      }
    }
    // Mirrored, a decreasing abscissa increases, which is what interpolate() expects.
    if (direction < 0) {
      for (double& v : rx) v = -v;
    }

    double scale = 0;
    double worst = 0;
    double worst_x = 0;
    std::size_t compared = 0;
    for (std::size_t k = 0; k < fx.size() && within(fx[k]); ++k) {
      const double at = direction * fx[k];
      const auto yi = interpolate(rx, ry, at);
      if (!yi) {
        o.detail = fmt::format("the results do not reach {} = {} of the reference", c.x, g(fx[k]));
        return o;
      }
      scale = std::max(scale, std::abs(fy[k]));
      const double deviation = std::abs(*yi - fy[k]);
      if (!(deviation <= worst) || compared == 0) {
        worst = deviation;
        worst_x = fx[k];
      }
      ++compared;
    }
    if (compared == 0) {
      o.detail = fmt::format("no reference point with {} {} {}", c.x,
                             direction > 0 ? "<=" : ">=", g(x_limit));
      return o;
    }
    const double relative = scale > 0 ? worst / scale : worst;
    o.measured = relative;
    o.passed = relative <= *c.rel_tol;
    o.detail = fmt::format(
        "{}({}) over {} reference points: max deviation {} = {:.3g}% of max |{}| {} "
        "at {} = {} (allowed {:.3g}%)",
        c.y, c.x, compared, g(worst), 100 * relative, c.y, g(scale), c.x, g(worst_x),
        100 * *c.rel_tol);
  } catch (const Error& e) {
    o.detail = e.what();
  }
  return o;
}

}  // namespace

const std::vector<double>& CsvColumns::at(const std::string& name) const {
  const auto it = columns.find(name);
  if (it != columns.end()) return it->second;
  std::string available;
  for (std::size_t i = 0; i < names.size(); ++i) available += (i > 0 ? ", " : "") + names[i];
  ErrorContext c;
  c.file = file.string();
  c.allowed = available;
  const std::string hint = closest_match(name, names);
  throw input_error(
      fmt::format("no column '{}'{}", name, hint.empty() ? "" : ", did you mean '" + hint + "'?"),
      c);
}

CsvColumns read_csv(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) {
    ErrorContext c;
    c.file = path.string();
    throw Error(ErrorKind::io, "cannot open CSV file", c);
  }
  CsvColumns out;
  out.file = path;
  std::string line;
  int line_number = 0;
  std::vector<std::vector<double>*> by_index;
  while (std::getline(in, line)) {
    ++line_number;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    const std::vector<std::string> fields = split_fields(t);
    ErrorContext c;
    c.file = path.string();
    c.line = line_number;
    c.column = 1;
    if (out.names.empty()) {
      std::set<std::string> seen;
      for (const auto& f : fields) {
        if (f.empty() || !seen.insert(f).second) {
          c.value = f;
          throw input_error("empty or repeated column name in CSV header", c);
        }
      }
      out.names = fields;
      for (const auto& f : fields) by_index.push_back(&out.columns[f]);
      continue;
    }
    if (fields.size() != out.names.size()) {
      c.allowed = fmt::format("{} values per row", out.names.size());
      throw input_error(fmt::format("row has {} values", fields.size()), c);
    }
    for (std::size_t i = 0; i < fields.size(); ++i) {
      const char* begin = fields[i].c_str();
      char* end = nullptr;
      const double v = std::strtod(begin, &end);
      if (fields[i].empty() || end != begin + fields[i].size()) {
        c.key = out.names[i];
        c.value = fields[i];
        c.allowed = "a number, nan or inf";
        throw input_error("not a number in CSV", c);
      }
      by_index[i]->push_back(v);
    }
  }
  if (out.names.empty()) {
    ErrorContext c;
    c.file = path.string();
    throw input_error("CSV file has no header", c);
  }
  return out;
}

std::vector<CheckSpec> read_checks(TableReader& root) {
  std::vector<CheckSpec> out;
  std::set<std::string> names;
  for (TableReader& t : root.tables("check")) {
    CheckSpec spec = read_one(t);
    if (!spec.name.empty() && !names.insert(spec.name).second) {
      ErrorContext e = t.context("name");
      e.allowed = "a name no other check uses";
      throw input_error("duplicate check name", e);
    }
    t.finish();
    out.push_back(std::move(spec));
  }
  return out;
}

bool quantity_matches(const std::string& quantity, const std::string& name) {
  std::size_t q = 0, n = 0;
  while (q <= quantity.size() && n <= name.size()) {
    const std::size_t q_end = std::min(quantity.find('.', q), quantity.size());
    const std::size_t n_end = std::min(name.find('.', n), name.size());
    const std::string_view qs(quantity.data() + q, q_end - q);
    const std::string_view ns(name.data() + n, n_end - n);
    const bool index = !qs.empty() && std::all_of(qs.begin(), qs.end(),
                                                  [](char c) { return c >= '0' && c <= '9'; });
    if (!(qs == ns || (ns == "<n>" && index))) return false;
    const bool q_done = q_end == quantity.size();
    const bool n_done = n_end == name.size();
    if (q_done || n_done) return q_done && n_done;
    q = q_end + 1;
    n = n_end + 1;
  }
  return false;
}

void check_quantities_exist(const std::vector<CheckSpec>& checks,
                            const std::vector<std::string>& names) {
  for (const CheckSpec& c : checks) {
    if (c.kind != CheckKind::scalar) continue;
    const bool known = std::any_of(names.begin(), names.end(), [&](const std::string& name) {
      return quantity_matches(c.quantity, name);
    });
    if (known) continue;
    ErrorContext e = c.quantity_context;
    // Listing several hundred names helps nobody: those of the same group ("stage.0.max.")
    // when it has any, else all of them when they are few.
    const std::string group = c.quantity.substr(0, c.quantity.rfind('.') + 1);
    std::vector<std::string> shown;
    for (const auto& name : names) {
      if (!group.empty() && name.starts_with(group)) shown.push_back(name);
    }
    constexpr std::size_t kMaxListed = 40;
    if (shown.empty() && names.size() <= kMaxListed) shown = names;
    std::string allowed;
    for (std::size_t i = 0; i < shown.size() && i < kMaxListed; ++i) {
      allowed += (i > 0 ? ", " : "") + shown[i];
    }
    if (shown.size() > kMaxListed)
      allowed += fmt::format(", ... ({} more)", shown.size() - kMaxListed);
    if (shown.size() < names.size()) {
      allowed += fmt::format("{}{} quantities in all (docs/results.md)",
                             allowed.empty() ? "" : "; ", names.size());
    }
    e.allowed = allowed;
    const std::string hint = closest_match(c.quantity, names);
    throw input_error(hint.empty()
                          ? "no such quantity for this case"
                          : fmt::format("no such quantity for this case; did you mean '{}'?", hint),
                      e);
  }
}

std::vector<CheckOutcome> evaluate(const std::vector<CheckSpec>& checks,
                                   const std::map<std::string, double>& quantities,
                                   const std::filesystem::path& out_dir, bool reduced) {
  std::vector<CheckOutcome> out;
  out.reserve(checks.size());
  for (const CheckSpec& c : checks) {
    if (c.full_only && reduced) {
      out.push_back({.name = c.name, .skipped = true, .detail = "skipped: full-size runs only"});
      continue;
    }
    out.push_back(c.kind == CheckKind::curve ? evaluate_curve(c, out_dir)
                                             : evaluate_scalar(c, quantities));
  }
  return out;
}

int count_passed(const std::vector<CheckOutcome>& outcomes) {
  return static_cast<int>(std::count_if(outcomes.begin(), outcomes.end(),
                                        [](const CheckOutcome& o) { return o.passed; }));
}

int count_failed(const std::vector<CheckOutcome>& outcomes) {
  return static_cast<int>(
      std::count_if(outcomes.begin(), outcomes.end(),
                    [](const CheckOutcome& o) { return !o.passed && !o.skipped; }));
}

std::string checks_json(const std::vector<CheckOutcome>& outcomes) {
  nlohmann::json list = nlohmann::json::array();
  int skipped = 0;
  for (const CheckOutcome& o : outcomes) {
    nlohmann::json j = {
        {"name", o.name}, {"passed", o.passed}, {"skipped", o.skipped}, {"detail", o.detail}};
    j["measured"] = o.measured && std::isfinite(*o.measured) ? nlohmann::json(*o.measured)
                                                             : nlohmann::json(nullptr);
    list.push_back(std::move(j));
    skipped += o.skipped ? 1 : 0;
  }
  const nlohmann::json doc = {{"passed", count_passed(outcomes)},
                              {"failed", count_failed(outcomes)},
                              {"skipped", skipped},
                              {"checks", list}};
  return doc.dump(2) + "\n";
}

}  // namespace liquefy::io
