#include "material/sanisand_model.hpp"

#include "material/parameter_reader.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <limits>
#include <map>

#include "material/model_support.hpp"
#include "material/sanisand_table.hpp"

namespace liquefy::material {
namespace {

constexpr std::array<StateVariableInfo, 21> kVariables{{
    {"p", "p", "Pa", "mean effective stress"},
    {"q", "q", "Pa", "deviatoric stress sqrt(3 J2)"},
    {"e", "e", "-", "void ratio"},
    {"psi", "ψ", "-", "state parameter e - e_c"},
    {"l", "l", "-", "strain liquefaction factor"},
    {"z_norm", "|z|", "-", "norm of the fabric-dilatancy tensor"},
    {"eq_plastic_strain", "e_eq^p", "-",
     "equivalent plastic deviatoric strain since the last reversal"},
    {"p_in", "p_in", "Pa", "mean effective stress at the last reversal"},
    {"alpha_xx", "α_xx", "-", "back-stress ratio"},
    {"alpha_yy", "α_yy", "-", "back-stress ratio"},
    {"alpha_zz", "α_zz", "-", "back-stress ratio"},
    {"alpha_xy", "α_xy", "-", "back-stress ratio"},
    {"alpha_yz", "α_yz", "-", "back-stress ratio"},
    {"alpha_xz", "α_xz", "-", "back-stress ratio"},
    {"z_xx", "z_xx", "-", "fabric-dilatancy tensor"},
    {"z_yy", "z_yy", "-", "fabric-dilatancy tensor"},
    {"z_zz", "z_zz", "-", "fabric-dilatancy tensor"},
    {"z_xy", "z_xy", "-", "fabric-dilatancy tensor"},
    {"z_yz", "z_yz", "-", "fabric-dilatancy tensor"},
    {"z_xz", "z_xz", "-", "fabric-dilatancy tensor"},
    {"alpha_in_norm", "|α_in|", "-", "norm of the back-stress ratio at the last reversal"},
}};

bool active(const SanisandParams& params, SanisandFeature feature) {
  switch (feature) {
    case SanisandFeature::overshooting:
      return params.overshooting;
    case SanisandFeature::sf:
      return params.sf;
    case SanisandFeature::core:
    case SanisandFeature::density:
      return true;
  }
  return true;
}

ModelDescription make_description() {
  ModelDescription d{.name = "sanisand",
                     .title =
                         "SANISAND (Dafalias–Manzari 2004) with the overshooting correction "
                         "and the SANISAND-Sf extension",
                     .parameters = {},
                     .switches = {{"sf", "the preset's",
                                   "SANISAND-Sf: the semifluidized-state extension (needs a "
                                   "preset with an Sf calibration)"},
                                  {"overshooting", "the preset's",
                                   "the overshooting correction of α_in after small reversals"}},
                     .presets = {},
                     .rules =
                         "preset is required; a key given sets that parameter over the "
                         "preset's value"};
  for (const auto& info : sanisand_parameters()) {
    d.parameters.push_back({info.key, info.symbol, info.unit, info.physical, info.typical,
                            std::numeric_limits<double>::quiet_NaN(), "the preset's",
                            info.meaning});
  }
  for (const auto& preset : sanisand_presets()) {
    d.presets.push_back({preset.name, preset.title, preset.source});
  }
  return d;
}

}  // namespace

const ModelDescription& SanisandModel::description() {
  static const ModelDescription d = make_description();
  return d;
}

SanisandParams SanisandModel::read(ParameterReader& keys, std::string& label) {
  std::vector<std::string> presets;
  for (const auto& preset : sanisand_presets()) presets.emplace_back(preset.name);
  const std::string preset = keys.required_choice("preset", presets);
  SanisandSwitches switches;
  switches.sf = keys.optional_flag("sf");
  switches.overshooting = keys.optional_flag("overshooting");
  std::map<std::string, double> overrides;
  for (const auto& info : sanisand_parameters()) {
    if (const auto value = keys.checked_number(info.key)) overrides[std::string(info.key)] = *value;
  }
  keys.require_complete();

  std::vector<std::string> warnings;
  SanisandParams params;
  try {
    params = sanisand_from_table(preset, overrides, switches, &warnings);
  } catch (const Error& e) {
    // A condition between parameters (m < c M, e_max > e_min, Sf on a preset without it):
    // located at the key it names, with the value the model saw.
    const std::string key = e.context().key.empty() ? "preset" : e.context().key;
    Error located = keys.error(key, e.message(), e.context().allowed);
    ErrorContext context = located.context();
    if (context.value.empty()) context.value = e.context().value;
    throw input_error(e.message(), std::move(context));
  }
  // The table's warnings start with the parameter's key: prefixed, they name the full key.
  for (const auto& warning : warnings) keys.warn(keys.full_key(warning));
  for (const auto& info : sanisand_parameters()) {
    const bool on = active(params, info.feature);
    if (!on && overrides.contains(std::string(info.key))) {
      keys.warn(fmt::format("{} has no effect: {} is off", keys.full_key(info.key),
                            info.feature == SanisandFeature::sf ? "sf" : "overshooting"));
    }
    if (on) keys.resolve(info.key, params.*info.field / info.to_si, info.unit);
  }
  // The cut-off the preset was calibrated with goes with the preset, for the reference model
  // too: a study comparing the two variants of one preset then differs in Sf alone.
  const SanisandPreset& chosen = *find_sanisand_preset(preset);
  if (!std::isnan(chosen.low_stress_ratio)) {
    keys.recommend_integration(
        {"low_stress_ratio", chosen.low_stress_ratio, fmt::format("preset {}", preset)});
  }
  keys.resolve_setting("preset", preset);
  keys.resolve_setting("sf", params.sf ? "true" : "false");
  keys.resolve_setting("overshooting", params.overshooting ? "true" : "false");
  label = fmt::format("{} ({})", params.sf ? "sanisand-sf" : "sanisand", preset);
  return params;
}

SanisandState initial_state(const SanisandParams& params, const Sym3& stress, double void_ratio) {
  return sanisand_initial_state(params, stress, void_ratio);
}

std::string_view model_name(const SanisandParams& params) {
  return params.sf ? "sanisand_sf" : "sanisand";
}

std::span<const StateVariableInfo> state_variables(const SanisandParams&) {
  return kVariables;
}

std::optional<double> state_variable(const SanisandState& s, std::string_view name) {
  if (auto value = support::common_variable(s.stress, s.void_ratio, name)) return value;
  if (name == "l") return s.liquefaction_factor;
  if (name == "z_norm") return tensor::norm(s.fabric);
  if (name == "eq_plastic_strain") return s.eq_plastic_strain;
  if (name == "p_in") return s.p_in;
  if (name == "alpha_in_norm") return tensor::norm(s.alpha_in);
  if (auto value = support::tensor_component(s.alpha, name, "alpha_")) return value;
  if (auto value = support::tensor_component(s.fabric, name, "z_")) return value;
  return std::nullopt;
}

std::optional<double> state_variable(const SanisandParams& params, const SanisandState& state,
                                     std::string_view name) {
  if (name == "psi") return state_parameter(params, state.void_ratio, tensor::mean(state.stress));
  return state_variable(state, name);
}

std::optional<double> yield_function_ratio(const SanisandParams& params,
                                           const SanisandState& state) {
  return yield_function(params, state.stress, state.alpha) / tensor::mean(state.stress);
}

std::string describe_variables(const SanisandState& s) {
  return fmt::format(
      ", alpha = {}, alpha_in = {}, alpha_in_previous = {}, z = {}, p_in = {:.17g}, "
      "eq_plastic_strain = {:.17g}, l = {:.17g}",
      support::components(s.alpha), support::components(s.alpha_in),
      support::components(s.alpha_in_previous), support::components(s.fabric), s.p_in,
      s.eq_plastic_strain, s.liquefaction_factor);
}

}  // namespace liquefy::material
