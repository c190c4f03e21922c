#pragma once
// The material library's one front door for case files: the lab, the continuum and the
// Python module read a [material] table (and an optional [integration] table) here, so a key
// means the same everywhere and a mistake gets the same message everywhere. Each model's keys,
// units, bounds, defaults and presets come from its description (material/registry.hpp).
//
//   [material]
//   model = "sanisand"        # default; "linear_elastic", "mohr_coulomb"
//   preset = "ottawa-f65"     # required for sanisand
//   sf = true                 # switches default to the preset's
//   c_l = 100                 # any parameter over the preset's value, case-file units
//
// Order of checks: `model`, then unknown keys (with "did you mean", or the model the key
// belongs to), then each value (type, finite, physical bounds: input error at file, line,
// key, value and allowed range), then missing required keys (all at once), then conditions
// between keys. Values outside their typical bounds become `warnings`.

#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "io/case_file.hpp"
#include "material/material.hpp"
#include "material/parameter_reader.hpp"

namespace toml {
inline namespace v3 {
class table;
}  // namespace v3
}  // namespace toml

namespace liquefy::material {

struct MaterialSpec {
  MaterialModel model;
  IntegrationOptions integration;
  std::string label;  ///< e.g. "sanisand-sf (ottawa-f65)"
  /// Every parameter as used (preset values, defaults and derived constants included), in
  /// case-file units, in the model's table order (for run.json).
  std::vector<ResolvedParameter> resolved;
  /// `model`, `preset` and switches as used.
  std::vector<ResolvedSetting> settings;
  std::vector<std::string> warnings;  ///< typical-bound violations, keys without effect
  /// [integration] values the material recommends (its preset's), applied by the reader
  /// unless the case sets the key.
  std::vector<IntegrationDefault> integration_defaults;
  /// Where each [integration] value of `integration` came from: "case", the recommending
  /// preset ("preset ottawa-f65") or "library default" (run.json "integration_source").
  std::map<std::string, std::string> integration_sources;
};

/// A case's [integration] options as used, with the source of each value.
struct ResolvedIntegration {
  IntegrationOptions options;
  std::map<std::string, std::string> sources;
};

/// The options every material update of a case uses: the library's defaults, over them the
/// defaults the case's materials recommend, over those the case's [integration] keys
/// (finishes the table). Materials of one model that recommend different values for a key
/// the case does not set are an input error asking the case to set it (the continuum
/// integrates all its zones with one set of options), located at `where` when the case has
/// no [integration] table.
ResolvedIntegration resolve_integration(std::optional<io::TableReader> integration,
                                        std::span<const MaterialSpec* const> materials,
                                        const ErrorContext& where = {});

/// Reads `material` (+ `integration` when given, or the material's recommended defaults over
/// the library's when not: the options resolve_integration gives this one material). `caller_keys`
/// are other keys of the same table that the caller reads itself (the continuum's `name`,
/// `density`, ...): they are not unknown. Does not call finish() on `material` (the caller may read
/// more keys); finishes `integration`.
MaterialSpec read_material(io::TableReader material,
                           std::optional<io::TableReader> integration = std::nullopt,
                           std::span<const std::string_view> caller_keys = {});

/// The same reader on tables built in memory (the Python module turns its dicts into TOML
/// tables): `source` names them in messages (as a file would be), keys read
/// "material.<key>" and "integration.<key>". Unknown keys are errors here (nothing else reads
/// these tables).
MaterialSpec read_material(const toml::table& material, const toml::table* integration,
                           const std::string& source);

/// [integration]: sub-stepping and kernel options over `base` (keys absent keep its values).
/// Finishes the table.
IntegrationOptions read_integration(io::TableReader integration,
                                    const IntegrationOptions& base = {});

/// The [integration] keys with their allowed values, defaults and meaning (docs, presets).
struct IntegrationKeyInfo {
  std::string key;
  std::string allowed;
  std::string default_text;
  std::string meaning;
};
std::vector<IntegrationKeyInfo> integration_keys();

/// run.json's record of a material: {"model", "label", "settings": {...}, "parameters":
/// {key: {"value", "unit"}}, "integration": {...}, "integration_source": {key: source},
/// "warnings": [...]}.
nlohmann::json material_json(const MaterialSpec& spec);

}  // namespace liquefy::material
