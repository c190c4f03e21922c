#include "io/case_file.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <toml++/toml.h>
#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

namespace liquefy::io {

namespace {

using nlohmann::json;

std::string type_name(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::table:
      return "table";
    case toml::node_type::array:
      return node.as_array()->is_array_of_tables() && !node.as_array()->empty() ? "array of tables"
                                                                                : "array";
    case toml::node_type::string:
      return "string";
    case toml::node_type::integer:
      return "integer";
    case toml::node_type::floating_point:
      return "number";
    case toml::node_type::boolean:
      return "boolean";
    case toml::node_type::date:
      return "date";
    case toml::node_type::time:
      return "time";
    case toml::node_type::date_time:
      return "date-time";
    case toml::node_type::none:
      break;
  }
  return "nothing";
}

/// The value as TOML would write it, so messages quote what the user typed.
std::string value_text(const toml::node& node) {
  std::ostringstream out;
  if (const auto* f = node.as_floating_point()) return fmt::format("{}", f->get());
  if (const auto* str = node.as_string()) return "\"" + str->get() + "\"";
  if (const auto* t = node.as_table()) {
    std::vector<std::string> items;
    for (const auto& [k, v] : *t) items.push_back(std::string(k.str()) + " = " + value_text(v));
    out << "{ " << fmt::format("{}", fmt::join(items, ", ")) << " }";
  } else if (const auto* a = node.as_array()) {
    std::vector<std::string> items;
    for (const auto& element : *a) items.push_back(value_text(element));
    out << "[" << fmt::format("{}", fmt::join(items, ", ")) << "]";
  } else {
    node.visit([&](const auto& n) { out << n; });
  }
  std::string s = out.str();
  constexpr std::size_t kMaxLength = 80;  // keep messages on one line for arrays of data
  if (s.size() > kMaxLength) s = s.substr(0, kMaxLength) + "...";
  return s;
}

/// JSON has no infinity: "inf" (a tolerance switched off) is kept as TOML spells it, not
/// turned into null.
json number_json(double x) {
  if (std::isfinite(x)) return x;
  return std::isnan(x) ? "nan" : x > 0 ? "inf" : "-inf";
}

json to_json(const toml::node& node) {
  if (const auto* t = node.as_table()) {
    json out = json::object();
    for (const auto& [k, v] : *t) out[std::string(k.str())] = to_json(v);
    return out;
  }
  if (const auto* a = node.as_array()) {
    json out = json::array();
    for (const auto& v : *a) out.push_back(to_json(v));
    return out;
  }
  if (const auto* v = node.as_integer()) return v->get();
  if (const auto* v = node.as_floating_point()) return number_json(v->get());
  if (const auto* v = node.as_boolean()) return v->get();
  if (const auto* v = node.as_string()) return v->get();
  return value_text(node);  // dates and times: keep their TOML spelling
}

bool is_index(const std::string& segment) {
  return !segment.empty() &&
         std::all_of(segment.begin(), segment.end(), [](char c) { return c >= '0' && c <= '9'; });
}

std::vector<std::string> split_dotted(const std::string& key) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = key.find('.', start);
    parts.push_back(key.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return parts;
}

std::string join(const std::vector<std::string>& items, const std::string& sep) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) out += sep;
    out += items[i];
  }
  return out;
}

// The fuzzer (fuzz/) spends most of its time in this table's comparisons when they are
// instrumented; their branches say nothing about the reader's paths.
#if defined(__clang__)
#define LIQUEFY_NO_COVERAGE [[clang::no_sanitize("coverage")]]
#else
#define LIQUEFY_NO_COVERAGE
#endif
LIQUEFY_NO_COVERAGE std::size_t edit_distance(const std::string& a, const std::string& b) {
  // Optimal string alignment: a swapped pair of letters counts as one edit (typo "nu" "un").
  const std::size_t n = a.size();
  const std::size_t m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i) {
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[n][m];
}

}  // namespace

bool Range::contains(double x) const {
  if (infinity_allowed && x == std::numeric_limits<double>::infinity()) return true;
  if (!std::isfinite(x)) return false;
  if (min_open ? !(x > min) : !(x >= min)) return false;
  if (max_open ? !(x < max) : !(x <= max)) return false;
  return true;
}

std::string Range::describe() const {
  const std::string finite = describe_range(min, max, min_open, max_open);
  return infinity_allowed ? finite + ", or inf (off)" : finite;
}

std::string closest_match(const std::string& word, const std::vector<std::string>& candidates) {
  auto lower = [](std::string s) {
    std::transform(s.begin(), s.end(), s.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return s;
  };
  const std::string w = lower(word);
  // Allow roughly one edit per three letters: "csrr" -> "csr", not "e0" -> "nu".
  const std::size_t threshold =
      std::max<std::size_t>(1, std::min<std::size_t>(3, (w.size() + 2) / 3));
  std::string best;
  std::size_t best_distance = threshold + 1;
  for (const auto& c : candidates) {
    // The distance is at least the difference in length: no O(n m) table for a key that
    // cannot be close (a pasted paragraph as a key).
    if ((w.size() > c.size() ? w.size() - c.size() : c.size() - w.size()) > threshold) continue;
    const std::size_t dist = edit_distance(w, lower(c));
    if (dist < best_distance && dist < std::max(w.size(), c.size())) {
      best = c;
      best_distance = dist;
    }
  }
  return best;
}

/// Bookkeeping shared by every reader of one case file.
struct TableReader::Shared {
  std::filesystem::path file;
  toml::table root;
  toml::table empty;  // what a reader of a missing required table looks at
  /// Dotted key of each `--set` -> the override as typed, for messages.
  std::map<std::string, std::string> overrides;
  json resolved = json::object();
  std::vector<std::string> warnings;
  std::function<void(const std::string&)> warning_sink;
  std::vector<std::string> read_order;  // dotted keys, first time asked

  void add_warning(const std::string& text) {
    if (std::find(warnings.begin(), warnings.end(), text) != warnings.end()) return;
    warnings.push_back(text);
    if (warning_sink) warning_sink(text);
  }

  struct TableInfo {
    const toml::table* table = nullptr;
    std::vector<std::string> asked;  // in the order readers asked, for suggestions
    std::vector<std::string> known;  // asked for with has() or declared: suggestions only
    std::vector<std::string> declared;
    bool has_declaration = false;
    std::vector<std::string> missing;
    std::vector<std::string> missing_allowed;
    bool accept_all = false;

    bool was_asked(const std::string& key) const {
      return std::find(asked.begin(), asked.end(), key) != asked.end();
    }
    /// What a misspelt key of this table is compared with.
    std::vector<std::string> candidates() const {
      std::vector<std::string> all = asked;
      for (const auto& k : known) {
        if (std::find(all.begin(), all.end(), k) == all.end()) all.push_back(k);
      }
      return all;
    }
  };
  std::map<std::string, TableInfo> tables;  // by dotted path

  /// The unknown-key error for `key` of the table at `path` (pointing at the key itself).
  Error unknown_key_error(const std::string& path, const TableInfo& info, const std::string& key,
                          const toml::node& value, const std::string& suggestion) const {
    const std::string prefix = path.empty() ? "" : path + ".";
    ErrorContext c = where(prefix + key, &value, info.table);
    if (c.line > 0) {
      for (const auto& [k, v] : *info.table) {
        if (std::string(k.str()) == key && k.source().begin.line > 0) {
          c.line = static_cast<int>(k.source().begin.line);
          c.column = static_cast<int>(k.source().begin.column);
        }
      }
    }
    const bool table = value.is_table();
    const bool array_of_tables =
        value.is_array() && value.as_array()->is_array_of_tables() && !value.as_array()->empty();
    std::string what = table             ? "unknown table"
                       : array_of_tables ? "unknown array of tables"
                                         : "unknown key";
    if (table || array_of_tables) {
      // A table is named the way it is written: [intial], [[stgae]].
      c.key.clear();
      c.value.clear();
      what = fmt::format("{} {}{}{}", what, table ? "[" : "[[", prefix + key, table ? "]" : "]]");
    }
    // A table that declares its keys lists them all (and any asked beyond them); otherwise
    // the keys the readers asked for so far.
    std::vector<std::string> listed = info.has_declaration ? info.declared : info.asked;
    if (info.has_declaration) {
      for (const auto& k : info.asked) {
        if (std::find(listed.begin(), listed.end(), k) == listed.end()) listed.push_back(k);
      }
    }
    if (!listed.empty()) c.allowed = "keys " + join(listed, ", ");
    if (suggestion.empty()) return input_error(what, c);
    return input_error(table ? fmt::format("{}; did you mean [{}{}]?", what, prefix, suggestion)
                       : array_of_tables
                           ? fmt::format("{}; did you mean [[{}{}]]?", what, prefix, suggestion)
                           : fmt::format("{}; did you mean '{}'?", what, suggestion),
                       c);
  }

  void apply_override(const std::string& text);

  TableInfo& info(const std::string& path, const toml::table* table) {
    TableInfo& i = tables[path];
    if (i.table == nullptr) i.table = table;
    return i;
  }

  /// The override that set `full_key` (or a table containing it), if any.
  const std::string* override_for(const std::string& full_key) const {
    for (const auto& [key, text] : overrides) {
      if (full_key == key || full_key.starts_with(key + ".") || full_key.starts_with(key + "[")) {
        return &text;
      }
    }
    return nullptr;
  }

  ErrorContext where(const std::string& full_key, const toml::node* node,
                     const toml::table* parent) const {
    ErrorContext c;
    c.file = file.string();
    c.key = full_key;
    if (const std::string* o = override_for(full_key)) {
      c.file += " (--set " + *o + ")";
    } else {
      const toml::node* located = node != nullptr ? node : parent;
      if (located != nullptr && located->source().begin.line > 0) {
        c.line = static_cast<int>(located->source().begin.line);
        c.column = static_cast<int>(located->source().begin.column);
      }
    }
    if (node != nullptr) c.value = value_text(*node);
    return c;
  }

  /// JSON location of a table path ("stage.0" -> resolved["stage"][0]), created if needed.
  json& resolved_at(const std::string& table_path) {
    json* at = &resolved;
    if (table_path.empty()) return *at;
    for (const auto& segment : split_dotted(table_path)) {
      if (at->is_array() && is_index(segment)) {
        const std::size_t i = std::stoul(segment);
        while (at->size() <= i) at->push_back(json::object());
        at = &(*at)[i];
      } else {
        if (!at->is_object()) *at = json::object();
        at = &(*at)[segment];
      }
    }
    return *at;
  }
};

TableReader::TableReader(std::shared_ptr<Shared> shared, const toml::table* table, std::string path)
    : shared_(std::move(shared)), table_(table), path_(std::move(path)) {
  shared_->info(path_, table_);
}

std::string TableReader::full_key(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

void TableReader::record(const std::string& key) {
  auto& asked = shared_->info(path_, table_).asked;
  if (std::find(asked.begin(), asked.end(), key) == asked.end()) {
    asked.push_back(key);
    shared_->read_order.push_back(full_key(key));
  }
}

const toml::node* TableReader::find(const std::string& key) {
  record(key);
  return table_->get(key);
}

bool TableReader::has(const std::string& key) const {
  auto& known = shared_->info(path_, table_).known;
  if (std::find(known.begin(), known.end(), key) == known.end()) known.push_back(key);
  return table_->contains(key);
}

void TableReader::expect_keys(const std::vector<std::string>& keys) {
  auto& i = shared_->info(path_, table_);
  i.has_declaration = true;
  for (const auto& k : keys) {
    if (std::find(i.declared.begin(), i.declared.end(), k) == i.declared.end()) {
      i.declared.push_back(k);
    }
    if (std::find(i.known.begin(), i.known.end(), k) == i.known.end()) i.known.push_back(k);
  }
  check_declared();
}

void TableReader::check_declared() const {
  const auto& i = shared_->info(path_, table_);
  if (!i.has_declaration || i.accept_all) return;
  // Report the first unknown key in file order, as a reader would meet it.
  const toml::key* first = nullptr;
  const toml::node* first_value = nullptr;
  for (const auto& [k, v] : *table_) {
    const std::string key(k.str());
    if (std::find(i.declared.begin(), i.declared.end(), key) != i.declared.end() ||
        i.was_asked(key)) {
      continue;
    }
    if (first == nullptr || k.source().begin.line < first->source().begin.line) {
      first = &k;
      first_value = &v;
    }
  }
  if (first == nullptr) return;
  const std::string key(first->str());
  throw shared_->unknown_key_error(path_, i, key, *first_value, closest_match(key, i.candidates()));
}

Error TableReader::error(const std::string& key, const std::string& message,
                         const std::string& allowed) const {
  ErrorContext c = context(key);
  if (!allowed.empty()) c.allowed = allowed;
  return input_error(message, std::move(c));
}

void TableReader::warn(const std::string& key, const std::string& message) {
  const Error e(ErrorKind::input, message, context(key));
  shared_->add_warning(e.what());
}

void TableReader::warn_outside(const std::string& key, double value, const Range& usual,
                               const std::string& why) {
  if (usual.contains(value)) return;
  warn(key, fmt::format("outside the usual range {}{}", usual.describe(),
                        why.empty() ? "" : ": " + why));
}

ErrorContext TableReader::context(const std::string& key) const {
  return shared_->where(full_key(key), table_->get(key), table_);
}

// Each typed read follows the same shape: absent -> default (recorded) or missing (recorded);
// present -> type check, then range check, each failure an input error at the key's location.

double TableReader::real(const std::string& key, const Range& range) {
  if (auto v = optional_real(key, range)) return *v;
  auto& i = shared_->info(path_, table_);
  i.missing.push_back(key);
  i.missing_allowed.push_back("number " + range.describe());
  return std::numeric_limits<double>::quiet_NaN();
}

double TableReader::real(const std::string& key, const Range& range, double default_value) {
  if (auto v = optional_real(key, range)) return *v;
  shared_->resolved_at(path_)[key] = number_json(default_value);
  return default_value;
}

std::optional<double> TableReader::optional_real(const std::string& key, const Range& range) {
  const toml::node* node = find(key);
  if (node == nullptr) return std::nullopt;
  double x = 0;
  if (const auto* f = node->as_floating_point()) {
    x = f->get();
  } else if (const auto* n = node->as_integer()) {
    x = static_cast<double>(n->get());
  } else {
    auto c = context(key);
    c.allowed = "number " + range.describe();
    throw input_error(fmt::format("expected a number, found {}", type_name(*node)), c);
  }
  if (!range.contains(x)) {
    auto c = context(key);
    c.allowed = range.describe();
    throw input_error(std::isfinite(x) ? "value out of range" : "not a finite number", c);
  }
  return x;
}

long long TableReader::integer(const std::string& key, long long min, long long max) {
  const toml::node* node = find(key);
  const std::string allowed = fmt::format("integer in [{}, {}]", min, max);
  if (node == nullptr) {
    auto& i = shared_->info(path_, table_);
    i.missing.push_back(key);
    i.missing_allowed.push_back(allowed);
    return min;
  }
  long long n = 0;
  if (const auto* v = node->as_integer()) {
    n = v->get();
  } else if (const auto* f = node->as_floating_point(); f != nullptr && std::isfinite(f->get()) &&
                                                        std::floor(f->get()) == f->get() &&
                                                        std::abs(f->get()) < 9.0e15) {
    // 1e4 is a natural way to write a step count (and --set n=1e4 parses as a float).
    n = static_cast<long long>(f->get());
  } else {
    auto c = context(key);
    c.allowed = allowed;
    throw input_error(fmt::format("expected an integer, found {}", type_name(*node)), c);
  }
  if (n < min || n > max) {
    auto c = context(key);
    c.allowed = allowed;
    throw input_error("value out of range", c);
  }
  return n;
}

long long TableReader::integer(const std::string& key, long long min, long long max,
                               long long default_value) {
  if (!table_->contains(key)) {
    record(key);
    shared_->resolved_at(path_)[key] = default_value;
    return default_value;
  }
  return integer(key, min, max);
}

bool TableReader::boolean(const std::string& key) {
  const toml::node* node = find(key);
  if (node == nullptr) {
    auto& i = shared_->info(path_, table_);
    i.missing.push_back(key);
    i.missing_allowed.push_back("true or false");
    return false;
  }
  if (const auto* b = node->as_boolean()) return b->get();
  auto c = context(key);
  c.allowed = "true or false";
  throw input_error(fmt::format("expected a boolean, found {}", type_name(*node)), c);
}

bool TableReader::boolean(const std::string& key, bool default_value) {
  if (!table_->contains(key)) {
    record(key);
    shared_->resolved_at(path_)[key] = default_value;
    return default_value;
  }
  return boolean(key);
}

std::string TableReader::string(const std::string& key) {
  const toml::node* node = find(key);
  if (node == nullptr) {
    auto& i = shared_->info(path_, table_);
    i.missing.push_back(key);
    i.missing_allowed.push_back("string");
    return {};
  }
  if (const auto* s = node->as_string()) return s->get();
  auto c = context(key);
  c.allowed = "string";
  throw input_error(fmt::format("expected a string, found {}", type_name(*node)), c);
}

std::string TableReader::string(const std::string& key, const std::string& default_value) {
  if (!table_->contains(key)) {
    record(key);
    shared_->resolved_at(path_)[key] = default_value;
    return default_value;
  }
  return string(key);
}

namespace {

std::string quoted_list(const std::vector<std::string>& items) {
  std::vector<std::string> q;
  q.reserve(items.size());
  for (const auto& s : items) q.push_back("\"" + s + "\"");
  return join(q, ", ");
}

}  // namespace

std::string TableReader::choice(const std::string& key, const std::vector<std::string>& allowed) {
  const toml::node* node = find(key);
  if (node == nullptr) {
    auto c = shared_->where(full_key(key), nullptr, table_);
    c.allowed = "one of " + quoted_list(allowed);
    throw input_error("missing required key", c);
  }
  const auto* s = node->as_string();
  if (s == nullptr) {
    auto c = context(key);
    c.allowed = "one of " + quoted_list(allowed);
    throw input_error(fmt::format("expected a string, found {}", type_name(*node)), c);
  }
  const std::string value = s->get();
  if (std::find(allowed.begin(), allowed.end(), value) != allowed.end()) return value;
  auto c = context(key);
  c.allowed = "one of " + quoted_list(allowed);
  const std::string suggestion = closest_match(value, allowed);
  throw input_error(suggestion.empty()
                        ? "unknown choice"
                        : fmt::format("unknown choice; did you mean \"{}\"?", suggestion),
                    c);
}

std::string TableReader::choice(const std::string& key, const std::vector<std::string>& allowed,
                                const std::string& default_value) {
  if (!table_->contains(key)) {
    record(key);
    shared_->resolved_at(path_)[key] = default_value;
    return default_value;
  }
  return choice(key, allowed);
}

std::vector<double> TableReader::reals(const std::string& key, const Range& range) {
  const toml::node* node = find(key);
  if (node == nullptr) {
    auto& i = shared_->info(path_, table_);
    i.missing.push_back(key);
    i.missing_allowed.push_back("array of numbers " + range.describe());
    return {};
  }
  const auto* array = node->as_array();
  if (array == nullptr) {
    auto c = context(key);
    c.allowed = "array of numbers " + range.describe();
    throw input_error(fmt::format("expected an array of numbers, found {}", type_name(*node)), c);
  }
  std::vector<double> out;
  out.reserve(array->size());
  for (std::size_t k = 0; k < array->size(); ++k) {
    const toml::node& element = *array->get(k);
    double x = 0;
    if (const auto* f = element.as_floating_point()) {
      x = f->get();
    } else if (const auto* n = element.as_integer()) {
      x = static_cast<double>(n->get());
    } else {
      auto c = context(key);
      c.key += fmt::format("[{}]", k);
      c.value = value_text(element);
      c.allowed = "number " + range.describe();
      throw input_error(fmt::format("expected a number, found {}", type_name(element)), c);
    }
    if (!range.contains(x)) {
      auto c = context(key);
      c.key += fmt::format("[{}]", k);
      c.value = value_text(element);
      c.allowed = range.describe();
      throw input_error(std::isfinite(x) ? "value out of range" : "not a finite number", c);
    }
    out.push_back(x);
  }
  return out;
}

std::vector<double> TableReader::reals(const std::string& key, const Range& range,
                                       const std::vector<double>& default_value) {
  if (!table_->contains(key)) {
    record(key);
    shared_->resolved_at(path_)[key] = default_value;
    return default_value;
  }
  return reals(key, range);
}

std::vector<std::string> TableReader::strings(const std::string& key,
                                              const std::vector<std::string>& default_value) {
  if (!table_->contains(key)) {
    record(key);
    shared_->resolved_at(path_)[key] = default_value;
    return default_value;
  }
  const toml::node* node = find(key);
  const auto* array = node->as_array();
  if (array == nullptr) {
    auto c = context(key);
    c.allowed = "array of strings";
    throw input_error(fmt::format("expected an array of strings, found {}", type_name(*node)), c);
  }
  std::vector<std::string> out;
  for (std::size_t k = 0; k < array->size(); ++k) {
    const toml::node& element = *array->get(k);
    const auto* text = element.as_string();
    if (text == nullptr) {
      auto c = context(key);
      c.key += fmt::format("[{}]", k);
      c.value = value_text(element);
      c.allowed = "a string";
      throw input_error(fmt::format("expected a string, found {}", type_name(element)), c);
    }
    out.push_back(text->get());
  }
  return out;
}

std::filesystem::path TableReader::path(const std::string& key) {
  const std::string text = string(key);
  if (text.empty()) return {};
  std::filesystem::path p(text);
  if (p.is_absolute()) return p;
  return shared_->file.parent_path() / p;
}

TableReader TableReader::table(const std::string& key) {
  if (auto t = optional_table(key)) return *t;
  auto& i = shared_->info(path_, table_);
  i.missing.push_back(key);
  i.missing_allowed.push_back(fmt::format("table [{}]", full_key(key)));
  return TableReader(shared_, &shared_->empty, full_key(key));
}

std::optional<TableReader> TableReader::optional_table(const std::string& key) {
  const toml::node* node = find(key);
  if (node == nullptr) return std::nullopt;
  const auto* t = node->as_table();
  if (t == nullptr) {
    auto c = context(key);
    c.allowed = fmt::format("table [{}]", full_key(key));
    throw input_error(fmt::format("expected a table, found {}", type_name(*node)), c);
  }
  return TableReader(shared_, t, full_key(key));
}

std::vector<TableReader> TableReader::tables(const std::string& key, bool required) {
  const toml::node* node = find(key);
  std::vector<TableReader> out;
  if (node == nullptr) {
    if (required) {
      auto& i = shared_->info(path_, table_);
      i.missing.push_back(key);
      i.missing_allowed.push_back(fmt::format("one or more [[{}]] tables", full_key(key)));
    }
    return out;
  }
  const auto* array = node->as_array();
  const std::string allowed = fmt::format("array of tables [[{}]]", full_key(key));
  if (array == nullptr) {
    auto c = context(key);
    c.allowed = allowed;
    throw input_error(fmt::format("expected an array of tables, found {}", type_name(*node)), c);
  }
  for (std::size_t k = 0; k < array->size(); ++k) {
    const auto* t = array->get(k)->as_table();
    if (t == nullptr) {
      auto c = context(key);
      c.key += fmt::format(".{}", k);
      c.value = value_text(*array->get(k));
      c.allowed = allowed;
      throw input_error(fmt::format("expected a table, found {}", type_name(*array->get(k))), c);
    }
    out.push_back(TableReader(shared_, t, fmt::format("{}.{}", full_key(key), k)));
  }
  return out;
}

void TableReader::accept_all() {
  shared_->info(path_, table_).accept_all = true;
}

std::vector<std::string> TableReader::keys() const {
  struct Entry {
    std::string key;
    std::uint32_t line, column;
  };
  std::vector<Entry> entries;
  for (const auto& [k, v] : *table_) {
    const auto& pos = v.source().begin;
    // Keys added by --set have no position (or the override's own): they sort last.
    const bool from_override = shared_->override_for(full_key(std::string(k.str()))) != nullptr;
    entries.push_back(
        {std::string(k.str()), from_override || pos.line == 0 ? UINT32_MAX : pos.line, pos.column});
  }
  std::stable_sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
    return a.line != b.line ? a.line < b.line : a.column < b.column;
  });
  std::vector<std::string> out;
  for (auto& e : entries) out.push_back(std::move(e.key));
  return out;
}

void TableReader::finish() {
  // This table and every table opened below it, so a forgotten finish() on a sub-table
  // still reports its typos.
  for (const auto& [path, info] : shared_->tables) {
    const bool below = path_.empty() || path == path_ || path.starts_with(path_ + ".");
    if (!below || info.accept_all) continue;
    for (const auto& [k, v] : *info.table) {
      const std::string key(k.str());
      if (info.was_asked(key)) continue;
      throw shared_->unknown_key_error(path, info, key, v, closest_match(key, info.candidates()));
    }
  }
  std::vector<std::string> missing;
  ErrorContext first;
  for (const auto& [path, info] : shared_->tables) {
    const bool below = path_.empty() || path == path_ || path.starts_with(path_ + ".");
    if (!below) continue;
    const std::string prefix = path.empty() ? "" : path + ".";
    for (std::size_t k = 0; k < info.missing.size(); ++k) {
      if (missing.empty()) {
        first = shared_->where(prefix + info.missing[k], nullptr, info.table);
        first.allowed = info.missing_allowed[k];
      }
      missing.push_back(
          fmt::format("'{}' ({})", prefix + info.missing[k], info.missing_allowed[k]));
    }
  }
  if (missing.size() == 1) throw input_error("missing required key", first);
  if (missing.size() > 1) {
    first.key.clear();
    first.allowed.clear();
    throw input_error(fmt::format("missing required keys: {}", join(missing, ", ")), first);
  }
}

// ---------------------------------------------------------------------------------------------

namespace {

/// `--set` value: TOML when it parses as one, a plain string otherwise ("toyoura").
toml::table parse_override_value(const std::string& text) {
  try {
    toml::table t = toml::parse("v = " + text, std::string_view{"--set"});
    const toml::node* v = t.get("v");
    if (v != nullptr && (v->is_date() || v->is_time() || v->is_date_time())) {
      t.insert_or_assign("v", text);  // nobody reads dates; "2024-01-01" was meant as text
    }
    return t;
  } catch (const toml::parse_error&) {
    toml::table t;
    t.insert_or_assign("v", text);
    return t;
  }
}

}  // namespace

CaseFile::CaseFile(std::shared_ptr<TableReader::Shared> shared) : shared_(std::move(shared)) {}

CaseFile CaseFile::parse(const std::string& text, const std::string& name,
                         const std::vector<std::string>& overrides) {
  auto shared = std::make_shared<TableReader::Shared>();
  shared->file = name;
  try {
    shared->root = toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    ErrorContext c;
    c.file = name;
    c.line = static_cast<int>(e.source().begin.line);
    c.column = static_cast<int>(e.source().begin.column);
    throw input_error(fmt::format("TOML syntax error: {}", e.description()), c);
  }
  for (const auto& o : overrides) shared->apply_override(o);
  shared->resolved = to_json(shared->root);
  return CaseFile(std::move(shared));
}

CaseFile CaseFile::load(const std::filesystem::path& file,
                        const std::vector<std::string>& overrides) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    ErrorContext c;
    c.file = file.string();
    throw input_error(std::filesystem::exists(file, ec) ? "case file is not a regular file"
                                                        : "case file not found",
                      c);
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    ErrorContext c;
    c.file = file.string();
    throw input_error("cannot open case file for reading", c);
  }
  std::ostringstream text;
  text << in.rdbuf();
  return parse(text.str(), file.string(), overrides);
}

TableReader CaseFile::root() {
  return TableReader(shared_, &shared_->root, "");
}

std::optional<Error> CaseFile::likely_typo() const {
  std::optional<Error> best;
  int best_line = 0, best_column = 0;
  for (const auto& [path, info] : shared_->tables) {
    if (info.accept_all || info.table == nullptr) continue;
    // Compared only with keys a reader wanted and did not find: a legal key that simply has
    // not been read yet (the reading stopped at the error) must not pass for a typo.
    std::vector<std::string> absent;
    for (const auto& k : info.candidates()) {
      if (!info.table->contains(k)) absent.push_back(k);
    }
    for (const auto& [k, v] : *info.table) {
      const std::string key(k.str());
      if (info.was_asked(key)) continue;
      const bool declared =
          info.has_declaration &&
          std::find(info.declared.begin(), info.declared.end(), key) != info.declared.end();
      if (declared) continue;
      // In a table that declares its keys, an undeclared key is an error for certain, and
      // any known key may be what was meant.
      const std::string suggestion =
          closest_match(key, info.has_declaration ? info.candidates() : absent);
      if (suggestion.empty() && !info.has_declaration) continue;
      const int line = static_cast<int>(k.source().begin.line);
      const int column = static_cast<int>(k.source().begin.column);
      if (!best || line < best_line || (line == best_line && column < best_column)) {
        best = shared_->unknown_key_error(path, info, key, v, suggestion);
        best_line = line;
        best_column = column;
      }
    }
  }
  return best;
}

bool CaseFile::was_read(const std::string& dotted_key) const {
  const auto& order = shared_->read_order;
  return std::find(order.begin(), order.end(), dotted_key) != order.end();
}

bool CaseFile::is_known(const std::string& dotted_key) const {
  if (was_read(dotted_key)) return true;
  const auto dot = dotted_key.rfind('.');
  const std::string path = dot == std::string::npos ? "" : dotted_key.substr(0, dot);
  const std::string key = dot == std::string::npos ? dotted_key : dotted_key.substr(dot + 1);
  const auto it = shared_->tables.find(path);
  if (it == shared_->tables.end()) return false;
  const auto& known = it->second.known;
  return std::find(known.begin(), known.end(), key) != known.end();
}

std::vector<std::string> CaseFile::read_keys() const {
  return shared_->read_order;
}

std::string CaseFile::suggest_read_key(const std::string& dotted_key) const {
  const auto last = [](const std::string& k) {
    const auto dot = k.rfind('.');
    return dot == std::string::npos ? k : k.substr(dot + 1);
  };
  const std::string tail = last(dotted_key);
  for (const auto& k : shared_->read_order) {
    if (k != dotted_key && last(k) == tail) return k;
  }
  if (std::string s = closest_match(dotted_key, shared_->read_order); !s.empty()) return s;
  std::vector<std::string> tails;
  for (const auto& k : shared_->read_order) tails.push_back(last(k));
  const std::string t = closest_match(tail, tails);
  if (t.empty()) return {};
  for (const auto& k : shared_->read_order) {
    if (last(k) == t) return k;
  }
  return {};
}

const std::vector<std::string>& CaseFile::warnings() const {
  return shared_->warnings;
}

void CaseFile::add_warning(const std::string& text) {
  shared_->add_warning(text);
}

void CaseFile::on_warning(std::function<void(const std::string&)> sink) {
  shared_->warning_sink = std::move(sink);
}

const std::filesystem::path& CaseFile::file() const {
  return shared_->file;
}

std::string CaseFile::name() const {
  return shared_->file.stem().string();
}

std::string CaseFile::resolved_json() const {
  return shared_->resolved.dump(2);
}

std::string CaseFile::toml_text() const {
  std::ostringstream out;
  out << toml::toml_formatter{shared_->root};
  return out.str() + "\n";
}

void TableReader::Shared::apply_override(const std::string& text) {
  Shared& shared = *this;
  ErrorContext c;
  c.file = shared.file.string() + " (--set " + text + ")";
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    c.value = text;
    c.allowed = "section.key=value, e.g. stage.0.csr=0.2";
    throw input_error("malformed --set override", c);
  }
  auto trim = [](std::string s) {
    const auto b = s.find_first_not_of(" \t");
    const auto e = s.find_last_not_of(" \t");
    return b == std::string::npos ? std::string{} : s.substr(b, e - b + 1);
  };
  const std::string key = trim(text.substr(0, eq));
  const std::string value = trim(text.substr(eq + 1));
  c.key = key;
  c.value = value;
  const std::vector<std::string> parts = split_dotted(key);
  if (std::any_of(parts.begin(), parts.end(), [](const std::string& p) { return p.empty(); })) {
    c.allowed = "dotted key such as material.nu or stage.0.csr";
    throw input_error("malformed key in --set override", c);
  }
  toml::table* table = &shared.root;
  std::string walked;
  for (std::size_t k = 0; k + 1 < parts.size(); ++k) {
    const std::string& part = parts[k];
    walked += (walked.empty() ? "" : ".") + part;
    toml::node* next = table->get(part);
    if (next == nullptr && is_index(parts[k + 1])) {
      c.allowed = fmt::format("indices of [[{}]] tables present in the case file", walked);
      throw input_error(fmt::format("the case has no [[{}]] to index", walked), c);
    }
    if (next == nullptr) {
      // A missing intermediate is a new table, so --set can add a whole [section].
      next = &table->insert_or_assign(part, toml::table{}).first->second;
    }
    if (auto* array = next->as_array()) {
      const std::string& index_text = parts[k + 1];
      if (!is_index(index_text)) {
        c.allowed = fmt::format("an index into [[{}]] ({} entries), e.g. {}.0.{}", walked,
                                array->size(), walked, index_text);
        throw input_error(fmt::format("'{}' is an array; address its elements by index", walked),
                          c);
      }
      const std::size_t index = std::stoul(index_text);
      if (index >= array->size()) {
        c.allowed = array->empty() ? "no index (the array is empty)"
                                   : fmt::format("index in [0, {}]", array->size() - 1);
        throw input_error(fmt::format("index {} out of range for '{}'", index, walked), c);
      }
      toml::node* element = array->get(index);
      ++k;
      walked += "." + index_text;
      if (k + 1 == parts.size()) {
        // The last segment is the index itself: replace that array element.
        toml::table parsed = parse_override_value(value);
        parsed.get("v")->visit([&](const auto& v) {
          array->replace(array->begin() + static_cast<std::ptrdiff_t>(index), v);
        });
        shared.overrides[key] = text;
        return;
      }
      next = element;
    }
    table = next->as_table();
    if (table == nullptr) {
      c.allowed = fmt::format("'{}' is a {}, not a table", walked, type_name(*next));
      throw input_error("cannot set a key inside a value", c);
    }
  }
  toml::table parsed = parse_override_value(value);
  parsed.get("v")->visit([&](const auto& v) { table->insert_or_assign(parts.back(), v); });
  shared.overrides[key] = text;
}

}  // namespace liquefy::io
