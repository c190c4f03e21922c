#pragma once
// What a material model publishes about its [material] table: every key with its unit, its
// physical bounds (outside: an input error), its typical bounds (outside: a warning), its
// default and its meaning, plus its switches and presets. The one reader (material/reader.hpp),
// `liquefy presets` and the key reference of docs/material.md are all generated from these
// descriptions, so a key cannot mean one thing in the lab and another in the continuum.
// A model reads its own parameters through a ParameterReader (material/parameter_reader.hpp).

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace liquefy::material {

struct Bounds {
  double min;
  double max;
  bool min_open = false;
  bool max_open = false;
  /// False for NaN and ±inf: a parameter is a finite number.
  bool contains(double value) const;
  std::string describe() const;
};

/// One numeric key of a model's [material] table.
struct ParameterInfo {
  std::string_view key;     ///< case-file key, e.g. "friction_deg"
  std::string_view symbol;  ///< the symbol a reader of the equations knows, e.g. "φ"
  std::string_view unit;    ///< unit of the case-file value ("-": dimensionless)
  Bounds physical;          ///< outside: input error
  Bounds typical;           ///< outside: warning
  /// Default in case-file units; NaN when the default is not a number (`default_text`).
  double default_value;
  /// The default in words when it is not a number: "required", "the preset's", "c cot φ".
  std::string_view default_text;
  std::string_view meaning;
};

/// A true/false key of a model's table.
struct SwitchInfo {
  std::string_view key;
  std::string_view default_text;
  std::string_view meaning;
};

struct PresetSummary {
  std::string_view name;
  std::string_view title;
  std::string_view source;
};

/// A model as case files see it.
struct ModelDescription {
  std::string_view name;   ///< the value of `model = ...`
  std::string_view title;  ///< one line
  std::vector<ParameterInfo> parameters;
  std::vector<SwitchInfo> switches;
  std::vector<PresetSummary> presets;  ///< `preset = ...` values (none: the model has none)
  std::string_view rules;              ///< how keys combine, one sentence ("" when free)

  const ParameterInfo* find(std::string_view key) const;
  /// Every key of the table: `model`, `preset` (if any), switches, parameters.
  std::vector<std::string> keys() const;
};

/// One state variable a model publishes (CSV column name = `name`).
struct StateVariableInfo {
  std::string_view name;    ///< e.g. "l", "psi", "alpha_xx"
  std::string_view symbol;  ///< the model's symbol
  std::string_view unit;    ///< "Pa", "-"
  std::string_view meaning;
};

/// One parameter as a run used it, in case-file units (run.json).
struct ResolvedParameter {
  std::string key;
  double value;
  std::string unit;
};

/// A non-numeric choice as a run used it (`model`, `preset`, switches), for run.json.
struct ResolvedSetting {
  std::string key;
  std::string value;  ///< "ottawa-f65", "true", ...
};

/// An [integration] value a model recommends for a material (a preset's calibrated low-stress
/// cut-off): it replaces the library's default for runs of that material, and a case's own
/// [integration] key still overrides it.
struct IntegrationDefault {
  std::string key;     ///< an [integration] key, e.g. "low_stress_ratio"
  double value;        ///< in the key's case-file unit
  std::string source;  ///< where it comes from, e.g. "preset ottawa-f65"
};

/// "12.5" for messages and tables; "–" for NaN.
std::string format_number(double value);

}  // namespace liquefy::material
