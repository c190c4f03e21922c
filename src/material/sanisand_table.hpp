#pragma once
// The one self-description of SANISAND(-Sf): every parameter with its case-file key (= the
// spec's symbol), unit, physical bounds (error), typical bounds (warning), default and
// meaning, plus the presets of spec 01. Parameter parsing, `liquefy presets`, CSV columns and
// docs/material.md are all generated from these tables so they cannot drift apart.

#include <limits>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "material/parameter_table.hpp"
#include "material/sanisand.hpp"

namespace liquefy::material {

/// Which switch makes a parameter active (inactive parameters are not validated).
enum class SanisandFeature { core, overshooting, sf, density };

struct SanisandParameterInfo {
  std::string_view key;     ///< case-file key, e.g. "p_th_kpa"
  std::string_view symbol;  ///< spec symbol, e.g. "p_th"
  std::string_view unit;    ///< unit of the case-file value
  std::string_view group;
  double SanisandParams::*field;
  double to_si;  ///< case-file value × to_si = value stored in SanisandParams
  Bounds physical;
  Bounds typical;
  double default_value;  ///< case-file units; NaN when only presets define it
  SanisandFeature feature;
  std::string_view meaning;
};

std::span<const SanisandParameterInfo> sanisand_parameters();
/// nullptr when `key` is not a SANISAND parameter.
const SanisandParameterInfo* find_sanisand_parameter(std::string_view key);

struct SanisandPreset {
  std::string_view name;
  std::string_view title;
  std::string_view source;
  SanisandParams params;  ///< SI; Sf constants NaN when the preset has no Sf calibration
  bool sf_available;
  /// The low-stress cut-off ε_m ([integration] low_stress_ratio) the preset was calibrated
  /// with, recommended for every run of it; NaN: the library's default.
  double low_stress_ratio = std::numeric_limits<double>::quiet_NaN();
};

std::span<const SanisandPreset> sanisand_presets();
const SanisandPreset* find_sanisand_preset(std::string_view name);

/// Switches a case file may set; unset ones keep the preset's choice.
struct SanisandSwitches {
  std::optional<bool> overshooting;
  std::optional<bool> sf;
};

/// Throws an input error naming the parameter, its value and the allowed range when a
/// physical bound (or a cross-parameter condition) is violated; appends a message per
/// typical-bound violation to `warnings` (the library prints nothing).
void validate(const SanisandParams& params, std::vector<std::string>* warnings = nullptr);

/// The preset `name` with case-file-unit overrides (keys of sanisand_parameters()) and
/// switches applied, validated.
SanisandParams sanisand_from_table(std::string_view preset_name,
                                   const std::map<std::string, double>& overrides = {},
                                   const SanisandSwitches& switches = {},
                                   std::vector<std::string>* warnings = nullptr);

/// A preset's value of a parameter in case-file units (NaN when the preset has none).
double preset_value(const SanisandPreset& preset, const SanisandParameterInfo& info);

/// `liquefy presets`: one line per preset.
std::string presets_listing();
/// `liquefy presets NAME`: every parameter with its value, unit and meaning.
std::string preset_description(std::string_view name);
/// `liquefy presets --markdown`: the parameter, preset and state-variable tables of
/// docs/material.md.
std::string sanisand_markdown_tables();

}  // namespace liquefy::material
