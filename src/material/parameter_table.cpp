#include "material/parameter_reader.hpp"

#include <fmt/format.h>

#include <algorithm>

#include <cmath>
#include <limits>
#include "core/error.hpp"

namespace liquefy::material {

bool Bounds::contains(double value) const {
  if (!std::isfinite(value)) return false;
  const bool above = min_open ? value > min : value >= min;
  const bool below = max_open ? value < max : value <= max;
  return above && below;
}

std::string Bounds::describe() const {
  return describe_range(min, max, min_open, max_open);
}

std::string format_number(double value) {
  if (std::isnan(value)) return "–";
  return fmt::format("{:g}", value);
}

const ParameterInfo* ModelDescription::find(std::string_view key) const {
  for (const auto& info : parameters) {
    if (info.key == key) return &info;
  }
  return nullptr;
}

std::vector<std::string> ModelDescription::keys() const {
  std::vector<std::string> out{"model"};
  if (!presets.empty()) out.emplace_back("preset");
  for (const auto& s : switches) out.emplace_back(s.key);
  for (const auto& p : parameters) out.emplace_back(p.key);
  return out;
}

ParameterReader::ParameterReader(io::TableReader table, const ModelDescription& model)
    : table_(std::move(table)), model_(model) {}

bool ParameterReader::has(std::string_view key) const {
  return table_.has(std::string(key));
}

std::string ParameterReader::full_key(std::string_view key) const {
  return table_.table_path().empty() ? std::string(key)
                                     : fmt::format("{}.{}", table_.table_path(), key);
}

const ParameterInfo& ParameterReader::info(std::string_view key) const {
  const ParameterInfo* found = model_.find(key);
  if (found == nullptr) {
    throw Error(
        ErrorKind::internal,
        fmt::format("model '{}' reads '{}', which its table does not list", model_.name, key));
  }
  return *found;
}

double ParameterReader::checked(const ParameterInfo& i, double value) const {
  // The reader has already rejected NaN, a wrong type and values outside the bounds; what is
  // left is ±inf at an unbounded end.
  if (!std::isfinite(value)) {
    throw error(i.key, "a parameter must be a finite number", i.physical.describe());
  }
  return value;
}

std::optional<double> ParameterReader::checked_number(std::string_view key) {
  const ParameterInfo& i = info(key);
  const io::Range range{i.physical.min, i.physical.max, i.physical.min_open, i.physical.max_open};
  const auto value = table_.optional_real(std::string(key), range);
  if (!value) return std::nullopt;
  return checked(i, *value);
}

std::optional<double> ParameterReader::optional_number(std::string_view key) {
  const auto value = checked_number(key);
  if (!value) return std::nullopt;
  const ParameterInfo& i = info(key);
  if (!i.typical.contains(*value)) {
    warn(fmt::format("{} = {} is outside the typical range {}", full_key(key),
                     format_number(*value), i.typical.describe()));
  }
  resolve(key, *value, i.unit);
  return value;
}

double ParameterReader::number(std::string_view key) {
  if (const auto value = optional_number(key)) return *value;
  const ParameterInfo& i = info(key);
  if (!std::isnan(i.default_value)) {
    // Through the case file's reader, so the resolved case in run.json shows the default.
    (void)table_.real(std::string(key), io::Range::any(), i.default_value);
    resolve(key, i.default_value, i.unit);
    return i.default_value;
  }
  missing_.push_back(std::string(key));
  missing_allowed_.push_back("number " + i.physical.describe());
  return std::numeric_limits<double>::quiet_NaN();
}

std::optional<bool> ParameterReader::optional_flag(std::string_view key) {
  const std::string k(key);
  if (!table_.has(k)) return std::nullopt;
  return table_.boolean(k);
}

std::string ParameterReader::required_choice(std::string_view key,
                                             const std::vector<std::string>& allowed) {
  const std::string k(key);
  if (table_.has(k)) return table_.choice(k, allowed);
  std::string list;
  for (const auto& a : allowed) list += fmt::format("{}\"{}\"", list.empty() ? "" : ", ", a);
  missing_.push_back(k);
  missing_allowed_.push_back("one of " + list);
  return {};
}

void ParameterReader::resolve(std::string_view key, double value, std::string_view unit) {
  for (auto& r : resolved_) {
    if (r.key == key) {
      r.value = value;
      r.unit = std::string(unit);
      return;
    }
  }
  resolved_.push_back({std::string(key), value, std::string(unit)});
}

void ParameterReader::resolve_setting(std::string_view key, std::string value) {
  settings_.push_back({std::string(key), std::move(value)});
}

void ParameterReader::warn(std::string message) {
  warnings_.push_back(std::move(message));
}

void ParameterReader::recommend_integration(IntegrationDefault value) {
  integration_defaults_.push_back(std::move(value));
}

Error ParameterReader::error(std::string_view key, std::string message, std::string allowed) const {
  ErrorContext context = table_.context(std::string(key));
  if (!allowed.empty()) context.allowed = std::move(allowed);
  return input_error(std::move(message), std::move(context));
}

void ParameterReader::require_complete() const {
  if (missing_.empty()) return;
  if (missing_.size() == 1) {
    ErrorContext context = table_.context(missing_.front());
    context.allowed = missing_allowed_.front();
    throw input_error("missing required key", std::move(context));
  }
  std::string list;
  for (std::size_t k = 0; k < missing_.size(); ++k) {
    list +=
        fmt::format("{}'{}' ({})", k == 0 ? "" : ", ", full_key(missing_[k]), missing_allowed_[k]);
  }
  ErrorContext context = table_.context(missing_.front());
  context.key.clear();
  throw input_error(fmt::format("missing required keys: {}", list), std::move(context));
}

}  // namespace liquefy::material
