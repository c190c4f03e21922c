#pragma once
// How a model reads its [material] table: the published bounds and defaults applied at the
// key's location in the case file, every value recorded as used.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.hpp"
#include "io/case_file.hpp"
#include "material/parameter_table.hpp"

namespace liquefy::material {

/// A model's view of its [material] table. Every read checks type, finiteness and the
/// physical bounds at the key's location (file, line, key, value, allowed range); a value
/// outside the typical bounds adds a warning. Missing required keys are collected and
/// reported together by require_complete().
class ParameterReader {
 public:
  ParameterReader(io::TableReader table, const ModelDescription& model);

  bool has(std::string_view key) const;
  /// The key's value; its published default when absent; NaN (and recorded as missing) when
  /// absent without a numeric default. Recorded as resolved.
  double number(std::string_view key);
  /// The key's value when present (checked and recorded), nullopt otherwise (not recorded).
  std::optional<double> optional_number(std::string_view key);
  /// The key's value when present, checked against the physical bounds only (no typical
  /// warning, not recorded): for models that validate their whole parameter set at once.
  std::optional<double> checked_number(std::string_view key);
  std::optional<bool> optional_flag(std::string_view key);
  /// `key` must be one of `allowed`; required (recorded as missing when absent).
  std::string required_choice(std::string_view key, const std::vector<std::string>& allowed);

  /// Records a value as used (derived constants, preset values) for run.json.
  void resolve(std::string_view key, double value, std::string_view unit);
  void resolve_setting(std::string_view key, std::string value);
  void warn(std::string message);
  /// Records an [integration] default the material recommends (reader.hpp applies it).
  void recommend_integration(IntegrationDefault value);
  /// An input error at `key`'s location (the table's when the key is absent).
  Error error(std::string_view key, std::string message, std::string allowed = {}) const;
  /// Throws one input error naming every missing required key.
  void require_complete() const;

  /// "material.c_l" (the dotted key in messages).
  std::string full_key(std::string_view key) const;
  const ModelDescription& model() const { return model_; }
  io::TableReader& table() { return table_; }

  std::vector<ResolvedParameter> take_resolved() { return std::move(resolved_); }
  std::vector<ResolvedSetting> take_settings() { return std::move(settings_); }
  std::vector<std::string> take_warnings() { return std::move(warnings_); }
  std::vector<IntegrationDefault> take_integration_defaults() {
    return std::move(integration_defaults_);
  }

 private:
  const ParameterInfo& info(std::string_view key) const;
  double checked(const ParameterInfo& info, double value) const;

  io::TableReader table_;
  const ModelDescription& model_;
  std::vector<std::string> missing_;
  std::vector<std::string> missing_allowed_;
  std::vector<ResolvedParameter> resolved_;
  std::vector<ResolvedSetting> settings_;
  std::vector<std::string> warnings_;
  std::vector<IntegrationDefault> integration_defaults_;
};

}  // namespace liquefy::material
