#include "material/sanisand_table.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "material/material.hpp"

namespace liquefy::material {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
using P = SanisandParams;
using F = SanisandFeature;

constexpr Bounds positive{0.0, kInf, true, false};
constexpr Bounds non_negative{0.0, kInf, false, false};

// clang-format off
const std::array<SanisandParameterInfo, 28> kParameters{{
  {"G0", "G0", "-", "elasticity", &P::G0, 1.0, positive, {50, 300}, kNaN, F::core,
   "shear modulus constant: G = G0 p_at (2.97 - e)^2/(1 + e) sqrt(p/p_at)"},
  {"nu", "ν", "-", "elasticity", &P::nu, 1.0, {0.0, 0.5, false, true}, {0.0, 0.4}, kNaN, F::core,
   "Poisson's ratio (K from G)"},
  {"M", "M", "-", "critical state", &P::M, 1.0, positive, {0.8, 1.8}, kNaN, F::core,
   "critical stress ratio in triaxial compression"},
  {"c", "c", "-", "critical state", &P::c, 1.0, {0.0, 1.0, true, false}, {0.6, 1.0}, kNaN, F::core,
   "ratio M_e/M_c of extension to compression critical stress ratios"},
  {"lambda_c", "λc", "-", "critical state", &P::lambda_c, 1.0, non_negative, {0.005, 0.1}, kNaN,
   F::core, "critical state line: e_c = e_c0 - λc (p/p_at)^ξ"},
  {"e_c0", "e_c0", "-", "critical state", &P::e_c0, 1.0, positive, {0.5, 1.2}, kNaN, F::core,
   "critical void ratio at p = 0"},
  {"xi", "ξ", "-", "critical state", &P::xi, 1.0, positive, {0.3, 1.0}, kNaN, F::core,
   "critical state line exponent"},
  {"m", "m", "-", "yield", &P::m, 1.0, positive, {0.005, 0.05}, kNaN, F::core,
   "opening of the yield cone"},
  {"h0", "h0'", "-", "plastic modulus", &P::h0, 1.0, positive, {1.0, 20.0}, kNaN, F::core,
   "plastic modulus constant (before the Sf factor)"},
  {"c_h", "c_h", "-", "plastic modulus", &P::c_h, 1.0, non_negative, {0.5, 1.1}, kNaN, F::core,
   "void ratio dependence of the plastic modulus: b0 ∝ (1 - c_h e)"},
  {"n_b", "n_b", "-", "plastic modulus", &P::n_b, 1.0, non_negative, {0.5, 4.0}, kNaN, F::core,
   "bounding surface: α_b ∝ g M exp(-n_b ψ) - m"},
  {"A0", "A0'", "-", "dilatancy", &P::A0, 1.0, non_negative, {0.1, 2.0}, kNaN, F::core,
   "dilatancy constant (before the Sf factor)"},
  {"n_d", "n_d", "-", "dilatancy", &P::n_d, 1.0, non_negative, {0.5, 5.0}, kNaN, F::core,
   "dilatancy surface: α_d ∝ g M exp(n_d ψ) - m"},
  {"z_max", "z_max", "-", "fabric", &P::z_max, 1.0, non_negative, {0.0, 50.0}, kNaN, F::core,
   "maximum of the fabric-dilatancy tensor"},
  {"c_z", "c_z", "-", "fabric", &P::c_z, 1.0, non_negative, {0.0, 2000.0}, kNaN, F::core,
   "rate of fabric evolution under dilation"},
  {"p_at_kpa", "p_at", "kPa", "normalisation", &P::p_at, 1e3, positive, {90.0, 110.0}, 100.0,
   F::core, "atmospheric pressure used to normalise p"},
  {"eq_plastic_strain_ref", "ē_eq^p", "-", "overshooting", &P::eq_plastic_strain_ref, 1.0,
   positive, {1e-5, 1e-3}, 1e-4, F::overshooting,
   "plastic strain since a reversal below which the previous α_in is kept"},
  {"n_bar", "n̄", "-", "overshooting", &P::n_bar, 1.0, positive, {0.5, 4.0}, 1.0,
   F::overshooting, "exponent of the α_in weighting f_α"},
  {"x", "x", "-", "Sf", &P::x, 1.0, non_negative, {1.0, 10.0}, kNaN, F::sf,
   "exponent of the h0/A0 reduction: φ = p_r^(x l) + f_l"},
  {"c_l", "c_l", "-", "Sf", &P::c_l, 1.0, non_negative, {10.0, 500.0}, kNaN, F::sf,
   "rate of growth of l"},
  {"p_inr_kpa", "p_inr", "kPa", "Sf", &P::p_inr, 1e3, positive, {5.0, 200.0}, kNaN, F::sf,
   "reference p_in of p_cyc = (p_in/p_inr)^a"},
  {"a", "a", "-", "Sf", &P::a, 1.0, non_negative, {0.0, 10.0}, kNaN, F::sf,
   "exponent of p_cyc"},
  {"c_r", "c_r", "-", "Sf", &P::c_r, 1.0, non_negative, {0.0, 1000.0}, kNaN, F::sf,
   "recovery of l under volume change"},
  {"p_th_kpa", "p_th", "kPa", "Sf", &P::p_th, 1e3, positive, {1.0, 50.0}, 10.0, F::sf,
   "threshold mean stress of the semifluidized range"},
  {"f_l", "f_l", "-", "Sf", &P::f_l, 1.0, non_negative, {0.0, 0.1}, 0.01, F::sf,
   "residual part of the h0/A0 factor"},
  {"n_l", "n_l", "-", "Sf", &P::n_l, 1.0, non_negative, {1.0, 10.0}, 8.0, F::sf,
   "exponent of (1 - l) in the growth of l"},
  {"e_min", "e_min", "-", "density", &P::e_min, 1.0, positive, {0.3, 1.0}, kNaN, F::density,
   "minimum void ratio (relative density D_r = (e_max - e)/(e_max - e_min))"},
  {"e_max", "e_max", "-", "density", &P::e_max, 1.0, positive, {0.5, 1.5}, kNaN, F::density,
   "maximum void ratio"},
}};
// clang-format on

// The presets as the spec's table lists them, one group of parameters a line.
// clang-format off
SanisandParams ottawa_f65() {
  SanisandParams p;
  p.G0 = 125; p.nu = 0.33; p.M = 1.26; p.c = 0.8; p.lambda_c = 0.0287; p.e_c0 = 0.78;
  p.xi = 0.7; p.m = 0.02; p.h0 = 4.6; p.c_h = 0.968; p.n_b = 2.3; p.A0 = 0.5; p.n_d = 2.5;
  p.z_max = 25; p.c_z = 500; p.p_at = 101.3e3;
  p.overshooting = true; p.eq_plastic_strain_ref = 1e-4; p.n_bar = 1;
  p.sf = true; p.x = 5.4; p.c_l = 220; p.p_inr = 25e3; p.a = 8; p.c_r = 0; p.p_th = 10e3;
  p.f_l = 0.01; p.n_l = 8;
  p.e_min = 0.5177; p.e_max = 0.8068;
  return p;
}

SanisandParams toyoura_sf() {
  SanisandParams p;
  p.G0 = 125; p.nu = 0.05; p.M = 1.25; p.c = 0.712; p.lambda_c = 0.019; p.e_c0 = 0.934;
  p.xi = 0.7; p.m = 0.02; p.h0 = 9; p.c_h = 0.968; p.n_b = 1.25; p.A0 = 0.4; p.n_d = 0.7;
  p.z_max = 20; p.c_z = 800; p.p_at = 100e3;
  p.overshooting = true; p.eq_plastic_strain_ref = 1e-4; p.n_bar = 1;
  p.sf = true; p.x = 4; p.c_l = 50; p.p_inr = 45e3; p.a = 0; p.c_r = 0; p.p_th = 10e3;
  p.f_l = 0.01; p.n_l = 8;
  p.e_min = 0.597; p.e_max = 0.977;
  return p;
}

SanisandParams toyoura_dm04() {
  SanisandParams p;
  p.G0 = 125; p.nu = 0.05; p.M = 1.25; p.c = 0.712; p.lambda_c = 0.019; p.e_c0 = 0.934;
  p.xi = 0.7; p.m = 0.01; p.h0 = 7.05; p.c_h = 0.968; p.n_b = 1.1; p.A0 = 0.704; p.n_d = 3.5;
  p.z_max = 4; p.c_z = 600; p.p_at = 100e3;
  p.overshooting = false; p.eq_plastic_strain_ref = 1e-4; p.n_bar = 1;
  p.sf = false; p.x = kNaN; p.c_l = kNaN; p.p_inr = kNaN; p.a = kNaN; p.c_r = kNaN;
  p.p_th = kNaN; p.f_l = kNaN; p.n_l = kNaN;
  p.e_min = 0.597; p.e_max = 0.977;
  return p;
}
// clang-format on

// ε_m of the Ottawa F-65 preset: the value `liquefy calibrate` finds (0.0197,
// examples/calibrate/02) for the source's x and c_l sensitivity studies on its DSS, which the
// library's 1e-4 misses by a factor of about two in strain (the source never states the ε_m of
// those runs); docs/material.md "Calibration and low-stress treatment".
constexpr double kOttawaLowStressRatio = 0.02;

const std::array<SanisandPreset, 3>& presets() {
  static const std::array<SanisandPreset, 3> table{{
      {"ottawa-f65", "Ottawa F-65 sand (LEAP-UCD-2017), SANISAND-Sf",
       "Barrero, Taiebat & Dafalias (2020) calibration for LEAP-UCD-2017; e_min/e_max from the "
       "LEAP batch (Gs = 2.665, dry densities 1475-1756 kg/m3)",
       ottawa_f65(), true, kOttawaLowStressRatio},
      {"toyoura", "Toyoura sand, SANISAND-Sf",
       "Barrero, Taiebat & Dafalias (2020) SANISAND-Sf calibration for Toyoura sand", toyoura_sf(),
       true, kNaN},
      {"toyoura-dm04", "Toyoura sand, original DM04 set (no overshooting correction, no Sf)",
       "Dafalias & Manzari (2004), J. Eng. Mech. 130(6), table 1", toyoura_dm04(), false, kNaN},
  }};
  return table;
}

bool active(const SanisandParams& params, SanisandFeature feature) {
  switch (feature) {
    case F::overshooting:
      return params.overshooting;
    case F::sf:
      return params.sf;
    case F::core:
    case F::density:
      return true;
  }
  return true;
}

std::string number(double value) {
  if (std::isnan(value)) return "–";
  return fmt::format("{:g}", value);
}

std::string feature_list(const SanisandParams& params, bool sf_available) {
  std::string out =
      params.overshooting ? "overshooting correction on" : "overshooting correction off";
  if (!sf_available) return out + ", Sf unavailable";
  return out + (params.sf ? ", Sf on" : ", Sf off");
}
}  // namespace

std::span<const SanisandParameterInfo> sanisand_parameters() {
  return kParameters;
}

const SanisandParameterInfo* find_sanisand_parameter(std::string_view key) {
  for (const auto& info : kParameters) {
    if (info.key == key) return &info;
  }
  return nullptr;
}

std::span<const SanisandPreset> sanisand_presets() {
  return presets();
}

const SanisandPreset* find_sanisand_preset(std::string_view name) {
  for (const auto& preset : presets()) {
    if (preset.name == name) return &preset;
  }
  return nullptr;
}

double preset_value(const SanisandPreset& preset, const SanisandParameterInfo& info) {
  return preset.params.*info.field / info.to_si;
}

void validate(const SanisandParams& params, std::vector<std::string>* warnings) {
  for (const auto& info : kParameters) {
    if (!active(params, info.feature)) continue;
    const double value = params.*info.field / info.to_si;
    if (!info.physical.contains(value)) {
      throw input_error(fmt::format("SANISAND parameter {} ({}) outside its physical range",
                                    info.key, info.symbol),
                        {.key = std::string(info.key),
                         .value = number(value),
                         .allowed = info.physical.describe()});
    }
    if (warnings != nullptr && !info.typical.contains(value)) {
      warnings->push_back(fmt::format("{} = {} is outside the typical range {} of calibrated sands",
                                      info.key, number(value), info.typical.describe()));
    }
  }
  // The yield cone must lie inside the critical surface in every Lode direction.
  if (!(params.m < params.c * params.M)) {
    throw input_error(
        "the yield cone opening m must be smaller than c·M (extension critical ratio)",
        {.key = "m",
         .value = number(params.m),
         .allowed = fmt::format("< c·M = {}", number(params.c * params.M))});
  }
  if (!(params.e_max > params.e_min)) {
    throw input_error("e_max must exceed e_min",
                      {.key = "e_max",
                       .value = number(params.e_max),
                       .allowed = fmt::format("> e_min = {}", number(params.e_min))});
  }
}

SanisandParams sanisand_from_table(std::string_view preset_name,
                                   const std::map<std::string, double>& overrides,
                                   const SanisandSwitches& switches,
                                   std::vector<std::string>* warnings) {
  const SanisandPreset* preset = find_sanisand_preset(preset_name);
  if (preset == nullptr) {
    std::string names;
    for (const auto& p : presets()) names += (names.empty() ? "" : ", ") + std::string(p.name);
    throw input_error("unknown SANISAND preset",
                      {.key = "preset", .value = std::string(preset_name), .allowed = names});
  }
  SanisandParams params = preset->params;
  if (switches.overshooting) params.overshooting = *switches.overshooting;
  if (switches.sf) {
    if (*switches.sf && !preset->sf_available) {
      throw input_error(fmt::format("preset '{}' has no Sf calibration", preset->name),
                        {.key = "sf", .value = "true", .allowed = "false"});
    }
    params.sf = *switches.sf;
  }
  for (const auto& [key, value] : overrides) {
    const SanisandParameterInfo* info = find_sanisand_parameter(key);
    if (info == nullptr) {
      std::string keys;
      for (const auto& p : kParameters) keys += (keys.empty() ? "" : ", ") + std::string(p.key);
      throw input_error("unknown SANISAND parameter",
                        {.key = key, .value = number(value), .allowed = keys});
    }
    params.*info->field = value * info->to_si;
  }
  validate(params, warnings);
  return params;
}

namespace {
/// The [integration] defaults a preset recommends, in words.
std::string integration_defaults_text(const SanisandPreset& preset) {
  if (std::isnan(preset.low_stress_ratio)) return "the library's";
  return fmt::format(
      "low_stress_ratio = {:g} (sf on and off; a case's [integration] key overrides it)",
      preset.low_stress_ratio);
}
}  // namespace

std::string presets_listing() {
  std::string out;
  for (const auto& preset : presets()) {
    out += fmt::format("{:<14} {} [{}]\n", preset.name, preset.title,
                       feature_list(preset.params, preset.sf_available));
  }
  return out;
}

std::string preset_description(std::string_view name) {
  const SanisandPreset* preset = find_sanisand_preset(name);
  if (preset == nullptr) {
    (void)sanisand_from_table(name);  // throws the input error listing the presets
    return {};
  }
  std::string out =
      fmt::format("{}: {}\nsource: {}\nfeatures: {}\nintegration: {}\n\n", preset->name,
                  preset->title, preset->source, feature_list(preset->params, preset->sf_available),
                  integration_defaults_text(*preset));
  out += fmt::format("{:<22} {:>10} {:<5} {}\n", "key", "value", "unit", "meaning");
  for (const auto& info : kParameters) {
    out += fmt::format("{:<22} {:>10} {:<5} {}\n", info.key, number(preset_value(*preset, info)),
                       info.unit, info.meaning);
  }
  return out;
}

std::string sanisand_markdown_tables() {
  std::string out = "### SANISAND(-Sf) parameters\n\n";
  out += "| key | symbol | unit | physical range (error) | typical range (warning) | default |";
  for (const auto& preset : presets()) out += fmt::format(" {} |", preset.name);
  out += " meaning |\n|---|---|---|---|---|---|";
  for (std::size_t i = 0; i < presets().size(); ++i) out += "---|";
  out += "---|\n";
  for (const auto& info : kParameters) {
    out +=
        fmt::format("| `{}` | {} | {} | {} | {} | {} |", info.key, info.symbol, info.unit,
                    info.physical.describe(), info.typical.describe(), number(info.default_value));
    for (const auto& preset : presets())
      out += fmt::format(" {} |", number(preset_value(preset, info)));
    out += fmt::format(" {} |\n", info.meaning);
  }
  out +=
      "\n### Presets\n\n| preset | features | [integration] defaults | source |\n"
      "|---|---|---|---|\n";
  for (const auto& preset : presets()) {
    out += fmt::format("| `{}` | {} | {} | {} |\n", preset.name,
                       feature_list(preset.params, preset.sf_available),
                       integration_defaults_text(preset), preset.source);
  }
  out +=
      "\n### SANISAND state variables (CSV columns)\n\n| name | symbol | unit | meaning |\n"
      "|---|---|---|---|\n";
  for (const auto& variable : state_variables(MaterialModel{SanisandParams{}})) {
    out += fmt::format("| `{}` | {} | {} | {} |\n", variable.name, variable.symbol, variable.unit,
                       variable.meaning);
  }
  return out;
}

}  // namespace liquefy::material
