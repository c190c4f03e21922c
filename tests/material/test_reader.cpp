// The one [material] reader: every model's table read back, errors at the key with its value,
// unknown keys first, typical-bound warnings, the in-memory (Python) entry point.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <toml++/toml.h>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>

#include "core/error.hpp"
#include "material/catalogue.hpp"
#include "material/reader.hpp"
#include "material/sanisand_table.hpp"

using namespace liquefy;
using namespace liquefy::material;

namespace {

MaterialSpec read(const std::string& material_toml, const std::string& integration_toml = "") {
  std::string text = "[material]\n" + material_toml + "\n";
  if (!integration_toml.empty()) text += "[integration]\n" + integration_toml + "\n";
  io::CaseFile file = io::CaseFile::parse(text, "case.toml", {});
  io::TableReader root = file.root();
  MaterialSpec spec = read_material(root.table("material"), root.optional_table("integration"));
  root.finish();
  return spec;
}

Error failure(const std::string& material_toml) {
  try {
    (void)read(material_toml);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::input) << e.what();
    return e;
  }
  ADD_FAILURE() << "no error for:\n" << material_toml;
  return Error(ErrorKind::internal, "none");
}

double resolved(const MaterialSpec& spec, const std::string& key) {
  for (const auto& r : spec.resolved) {
    if (r.key == key) return r.value;
  }
  ADD_FAILURE() << key << " not resolved";
  return std::nan("");
}

bool has_warning(const MaterialSpec& spec, const std::string& text) {
  for (const auto& w : spec.warnings) {
    if (w.find(text) != std::string::npos) return true;
  }
  return false;
}

/// A value strictly inside both bounds of a parameter (the typical range's middle).
template <class Info>
double inside(const Info& info) {
  const double lo = std::max(info.typical.min, info.physical.min);
  const double hi = std::min(info.typical.max, info.physical.max);
  return 0.5 * (lo + hi);
}

}  // namespace

TEST(MaterialReader, EveryRegisteredModelReadsItsOwnTableBack) {
  // Each model's non-preset keys at values inside their bounds come back, in case-file units,
  // as resolved parameters; nothing warns. Elastic constants as K + G.
  for (const ModelDescription* d : model_descriptions()) {
    if (!d->presets.empty()) continue;
    std::string text = fmt::format("model = \"{}\"\n", d->name);
    for (const auto& p : d->parameters) {
      if (p.key == "young_modulus_mpa" || p.key == "poisson_ratio") continue;
      if (p.key == "dilation_deg") continue;  // bounded by friction_deg: below
      if (p.key == "tensile_strength_kpa") continue;
      text += fmt::format("{} = {}\n", p.key, inside(*d->find(p.key)));
    }
    if (d->find("dilation_deg") != nullptr) text += "dilation_deg = 5\n";
    const MaterialSpec spec = read(text);
    EXPECT_EQ(model_name(spec.model), d->name);
    EXPECT_TRUE(spec.warnings.empty()) << d->name << ": " << spec.warnings.front();
    for (const auto& p : d->parameters) {
      if (text.find(std::string(p.key) + " = ") == std::string::npos) continue;
      const double given = p.key == "dilation_deg" ? 5.0 : inside(p);
      EXPECT_NEAR(resolved(spec, std::string(p.key)), given, 1e-12 * std::abs(given)) << p.key;
    }
    // Every parameter of the table is resolved (defaults and derived constants included).
    EXPECT_EQ(spec.resolved.size(), d->parameters.size()) << d->name;
  }
}

TEST(MaterialReader, SanisandPresetValuesAndOverridesAreResolved) {
  for (const auto& preset : sanisand_presets()) {
    const MaterialSpec spec = read(fmt::format("preset = \"{}\"", preset.name));
    EXPECT_TRUE(spec.warnings.empty()) << preset.name << ": " << spec.warnings.front();
    const auto& params = std::get<SanisandParams>(spec.model);
    for (const auto& info : sanisand_parameters()) {
      const bool active = (info.feature != SanisandFeature::sf || params.sf) &&
                          (info.feature != SanisandFeature::overshooting || params.overshooting);
      if (active) {
        EXPECT_EQ(resolved(spec, std::string(info.key)), preset_value(preset, info));
      }
    }
    EXPECT_EQ(spec.label,
              fmt::format("{} ({})", params.sf ? "sanisand-sf" : "sanisand", preset.name));
  }
  // Every parameter by its key, over the preset's value, to the same model as the library's.
  for (const auto& info : sanisand_parameters()) {
    const double value = inside(info) * (info.key == "m" ? 0.5 : 1.0);  // m < c M
    const MaterialSpec spec =
        read(fmt::format("preset = \"ottawa-f65\"\n{} = {}", info.key, value));
    EXPECT_EQ(resolved(spec, std::string(info.key)), value) << info.key;
    const SanisandParams expected =
        sanisand_from_table("ottawa-f65", {{std::string(info.key), value}});
    EXPECT_EQ(std::get<SanisandParams>(spec.model).*info.field, expected.*info.field) << info.key;
  }
}

TEST(MaterialReader, ElasticConstantsEitherPairGiveTheSameModel) {
  const MaterialSpec moduli =
      read("model = \"linear_elastic\"\nbulk_modulus_mpa = 80\nshear_modulus_mpa = 45");
  const double young = resolved(moduli, "young_modulus_mpa");
  const double nu = resolved(moduli, "poisson_ratio");
  EXPECT_NEAR(young, 9.0 * 80 * 45 / (3.0 * 80 + 45), 1e-12);
  const MaterialSpec pair = read(fmt::format(
      "model = \"linear_elastic\"\nyoung_modulus_mpa = {:.17g}\npoisson_ratio = {:.17g}", young,
      nu));
  const auto& a = std::get<LinearElasticParams>(moduli.model);
  const auto& b = std::get<LinearElasticParams>(pair.model);
  EXPECT_NEAR(b.bulk_modulus, a.bulk_modulus, 1e-6);
  EXPECT_NEAR(b.shear_modulus, a.shear_modulus, 1e-6);

  const Error both = failure(
      "model = \"linear_elastic\"\nbulk_modulus_mpa = 80\nshear_modulus_mpa = 45\npoisson_ratio = "
      "0.3");
  EXPECT_EQ(both.message(), "give one pair of elastic constants, not both");
  const Error none = failure("model = \"mohr_coulomb\"\nfriction_deg = 30");
  EXPECT_EQ(none.message(), "missing elastic constants");
  const Error half = failure("model = \"linear_elastic\"\nyoung_modulus_mpa = 80");
  EXPECT_EQ(half.message(), "missing required key");
  EXPECT_EQ(half.context().key, "material.poisson_ratio");
}

TEST(MaterialReader, ErrorsNameFileLineKeyValueAndRange) {
  const Error e = failure("preset = \"ottawa-f65\"\nc_l = -5");
  EXPECT_EQ(e.context().file, "case.toml");
  EXPECT_EQ(e.context().line, 3);
  EXPECT_EQ(e.context().key, "material.c_l");
  EXPECT_EQ(e.context().value, "-5");
  EXPECT_EQ(e.context().allowed, ">= 0");
  // Infinity passes an unbounded range but is not a parameter.
  const Error inf = failure("preset = \"ottawa-f65\"\nG0 = inf");
  EXPECT_EQ(inf.context().key, "material.G0");
  EXPECT_NE(inf.message().find("finite"), std::string::npos);
  const Error nan = failure("preset = \"ottawa-f65\"\nG0 = nan");
  EXPECT_EQ(nan.context().key, "material.G0");
  const Error type = failure("preset = \"ottawa-f65\"\nG0 = \"big\"");
  EXPECT_EQ(type.message(), "expected a number, found string");
}

TEST(MaterialReader, UnknownKeysComeFirstWithTheirValueAndASuggestion) {
  // The typo is reported although c_l's value is out of range too; the value slot holds the
  // value, not the key (the old "'material.e0' = e0").
  const Error e = failure("preset = \"ottawa-f65\"\nc_l = -5\ne0 = 0.7");
  EXPECT_EQ(e.context().key, "material.e0");
  EXPECT_EQ(e.context().value, "0.7");
  const Error typo = failure("preset = \"ottawa-f65\"\nc_ll = 100");
  EXPECT_EQ(typo.message(), "unknown key; did you mean 'c_l'?");
  const Error renamed = failure("model = \"linear_elastic\"\nyoung_mpa = 80\npoisson_ratio = 0.3");
  EXPECT_EQ(renamed.message(), "unknown key; did you mean 'young_modulus_mpa'?");
  const Error other = failure(
      "model = \"linear_elastic\"\nbulk_modulus_mpa = 80\n"
      "shear_modulus_mpa = 45\nfriction_deg = 30");
  EXPECT_EQ(
      other.message(),
      "'friction_deg' is not a key of model \"linear_elastic\" (it is one of \"mohr_coulomb\")");
  const Error model = failure("model = \"mohr-coulomb\"");
  EXPECT_EQ(model.context().key, "material.model");
  EXPECT_NE(model.message().find("did you mean \"mohr_coulomb\""), std::string::npos);
  const Error preset = failure("sf = true");
  EXPECT_EQ(preset.message(), "missing required key");
  EXPECT_EQ(preset.context().key, "material.preset");
}

TEST(MaterialReader, ConditionsBetweenKeysAreLocated) {
  const Error cone = failure("preset = \"ottawa-f65\"\nm = 1.5");
  EXPECT_EQ(cone.context().key, "material.m");
  EXPECT_EQ(cone.context().line, 3);
  const Error sf = failure("preset = \"toyoura-dm04\"\nsf = true");
  EXPECT_EQ(sf.context().key, "material.sf");
  const Error dilation = failure(
      "model = \"mohr_coulomb\"\nbulk_modulus_mpa = 1\nshear_modulus_mpa = 1\nfriction_deg = 20\n"
      "dilation_deg = 25");
  EXPECT_EQ(dilation.context().key, "material.dilation_deg");
  EXPECT_EQ(dilation.context().allowed, "[0, friction_deg = 20]");
  const Error tension = failure(
      "model = \"mohr_coulomb\"\nbulk_modulus_mpa = 1\nshear_modulus_mpa = 1\nfriction_deg = 45\n"
      "cohesion_kpa = 10\ntensile_strength_kpa = 11");
  EXPECT_EQ(tension.context().key, "material.tensile_strength_kpa");
}

TEST(MaterialReader, SuspiciousButLegalValuesWarn) {
  const MaterialSpec high = read("preset = \"ottawa-f65\"\nc_l = 1000");
  EXPECT_TRUE(has_warning(high, "material.c_l = 1000 is outside the typical range [10, 500]"));
  const MaterialSpec off = read("preset = \"toyoura-dm04\"\nc_l = 100");
  EXPECT_TRUE(has_warning(off, "material.c_l has no effect: sf is off"));
  const MaterialSpec soft = read(
      "model = \"linear_elastic\"\nbulk_modulus_mpa = 0.08\n"
      "shear_modulus_mpa = 45");
  EXPECT_TRUE(has_warning(soft, "material.bulk_modulus_mpa = 0.08 is outside the typical range"));
}

TEST(MaterialReader, MohrCoulombDefaultsAndTheApex) {
  const MaterialSpec spec = read(
      "model = \"mohr_coulomb\"\nbulk_modulus_mpa = 622\nshear_modulus_mpa = 239\nfriction_deg = "
      "31\n"
      "cohesion_kpa = 10");
  const auto& params = std::get<MohrCoulombParams>(spec.model);
  EXPECT_EQ(params.dilation_deg, 0.0);
  EXPECT_NEAR(params.tensile_strength, 10e3 / std::tan(31 * std::numbers::pi / 180), 1e-9);
  EXPECT_NEAR(resolved(spec, "tensile_strength_kpa"), 10 / std::tan(31 * std::numbers::pi / 180),
              1e-12);
  EXPECT_EQ(params.bulk_modulus, 622e6);
}

TEST(MaterialReader, IntegrationTableIsReadAndChecked) {
  const MaterialSpec spec =
      read("preset = \"ottawa-f65\"", "kernel = \"cutting_plane\"\nsubstep_tolerance = inf");
  EXPECT_EQ(spec.integration.kernel, PlasticKernel::cutting_plane);
  EXPECT_TRUE(std::isinf(spec.integration.substep_tolerance));
  const IntegrationOptions defaults;
  EXPECT_EQ(read("preset = \"ottawa-f65\"").integration.rotation_tolerance,
            defaults.rotation_tolerance);
  try {
    (void)read("preset = \"ottawa-f65\"", "yield_tolerance = inf");
    ADD_FAILURE() << "infinite yield tolerance accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.context().key, "integration.yield_tolerance");
  }
  try {
    (void)read("preset = \"ottawa-f65\"", "kernell = \"midpoint\"");
    ADD_FAILURE() << "typo accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean 'kernel'"), std::string::npos) << e.what();
  }
}

TEST(MaterialReader, InMemoryTablesGetTheCaseFileMessages) {
  toml::table material{{"preset", "ottawa-f65"}, {"c_l", -5.0}};
  try {
    (void)read_material(material, nullptr, "python dict");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    const Error from_file = failure("preset = \"ottawa-f65\"\nc_l = -5.0");
    EXPECT_EQ(e.message(), from_file.message());
    EXPECT_EQ(e.context().key, from_file.context().key);
    EXPECT_EQ(e.context().allowed, from_file.context().allowed);
    EXPECT_EQ(e.context().file, "python dict");
  }
  toml::table ok{{"preset", "toyoura"}, {"c_l", 100.0}};
  toml::table integration{{"kernel", "midpoint"}};
  const MaterialSpec spec = read_material(ok, &integration, "python dict");
  EXPECT_EQ(std::get<SanisandParams>(spec.model).c_l, 100.0);
  EXPECT_EQ(spec.integration.kernel, PlasticKernel::midpoint);
}

TEST(MaterialReader, RunJsonRecordsEveryParameterAsUsed) {
  const MaterialSpec spec = read("preset = \"ottawa-f65\"\nsf = false\nh0 = 5");
  const nlohmann::json j = material_json(spec);
  EXPECT_EQ(j["label"], "sanisand (ottawa-f65)");
  EXPECT_EQ(j["settings"]["model"], "sanisand");
  EXPECT_EQ(j["settings"]["preset"], "ottawa-f65");
  EXPECT_EQ(j["settings"]["sf"], false);
  EXPECT_EQ(j["parameters"]["h0"]["value"], 5.0);
  EXPECT_EQ(j["parameters"]["G0"]["value"], 125.0);
  EXPECT_EQ(j["parameters"]["p_at_kpa"]["unit"], "kPa");
  EXPECT_FALSE(j["parameters"].contains("c_l"));  // Sf off: not used
  EXPECT_EQ(j["integration"]["kernel"], "relaxed_midpoint");
}

TEST(MaterialReader, APresetsIntegrationDefaultAppliesUnlessTheCaseSetsTheKey) {
  const IntegrationOptions library;
  for (const char* sf : {"true", "false"}) {
    const MaterialSpec spec = read(fmt::format("preset = \"ottawa-f65\"\nsf = {}", sf));
    EXPECT_EQ(spec.integration.low_stress_ratio, 0.02) << sf;
    EXPECT_EQ(spec.integration_sources.at("low_stress_ratio"), "preset ottawa-f65");
    EXPECT_EQ(spec.integration.substep_tolerance, library.substep_tolerance);
    EXPECT_EQ(spec.integration_sources.at("substep_tolerance"), "library default");
  }
  const MaterialSpec own = read("preset = \"ottawa-f65\"", "low_stress_ratio = 1e-4");
  EXPECT_EQ(own.integration.low_stress_ratio, 1e-4);
  EXPECT_EQ(own.integration_sources.at("low_stress_ratio"), "case");
  const MaterialSpec other = read("preset = \"ottawa-f65\"", "kernel = \"midpoint\"");
  EXPECT_EQ(other.integration.low_stress_ratio, 0.02);
  EXPECT_EQ(other.integration.kernel, PlasticKernel::midpoint);
  EXPECT_EQ(other.integration_sources.at("kernel"), "case");
  const MaterialSpec toyoura = read("preset = \"toyoura\"");
  EXPECT_EQ(toyoura.integration.low_stress_ratio, library.low_stress_ratio);
  EXPECT_EQ(toyoura.integration_sources.at("low_stress_ratio"), "library default");

  const nlohmann::json j = material_json(read("preset = \"ottawa-f65\""));
  EXPECT_EQ(j["integration"]["low_stress_ratio"], 0.02);
  EXPECT_EQ(j["integration_source"]["low_stress_ratio"], "preset ottawa-f65");
  EXPECT_NE(catalogue_entry("ottawa-f65").find("low_stress_ratio = 0.02"), std::string::npos);
}

TEST(MaterialReader, MaterialsNeedingDifferentIntegrationDefaultsNeedTheCaseToChoose) {
  const MaterialSpec ottawa = read("preset = \"ottawa-f65\"");
  const MaterialSpec toyoura = read("preset = \"toyoura\"");
  const MaterialSpec elastic =
      read("model = \"linear_elastic\"\nbulk_modulus_mpa = 80\nshear_modulus_mpa = 45");
  const MaterialSpec* both[] = {&ottawa, &toyoura};
  try {
    (void)resolve_integration(std::nullopt, both, {.file = "case.toml"});
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::input);
    EXPECT_EQ(e.context().key, "integration.low_stress_ratio");
    EXPECT_EQ(e.context().file, "case.toml");
    EXPECT_NE(e.message().find("preset ottawa-f65"), std::string::npos) << e.message();
  }
  io::CaseFile file =
      io::CaseFile::parse("[integration]\nlow_stress_ratio = 1e-3\n", "case.toml", {});
  const ResolvedIntegration chosen = resolve_integration(file.root().table("integration"), both);
  EXPECT_EQ(chosen.options.low_stress_ratio, 1e-3);
  EXPECT_EQ(chosen.sources.at("low_stress_ratio"), "case");
  // Another model does not use the cut-off: the preset's value applies to the case.
  const MaterialSpec* mixed[] = {&elastic, &ottawa};
  const ResolvedIntegration one = resolve_integration(std::nullopt, mixed);
  EXPECT_EQ(one.options.low_stress_ratio, 0.02);
  EXPECT_EQ(one.sources.at("low_stress_ratio"), "preset ottawa-f65");
}

TEST(MaterialReader, CatalogueCoversEveryModelAndPreset) {
  const std::string listing = catalogue_listing();
  const std::string markdown = catalogue_markdown();
  for (const ModelDescription* d : model_descriptions()) {
    EXPECT_NE(listing.find(d->name), std::string::npos) << d->name;
    const std::string entry = catalogue_entry(d->name);
    for (const auto& p : d->parameters) {
      EXPECT_NE(entry.find(p.key), std::string::npos) << d->name << " " << p.key;
      EXPECT_NE(markdown.find(fmt::format("`{}`", p.key)), std::string::npos) << p.key;
    }
  }
  for (const auto& preset : sanisand_presets()) {
    EXPECT_NE(listing.find(preset.name), std::string::npos);
    EXPECT_NE(catalogue_entry(preset.name).find(preset.source), std::string::npos);
  }
  for (const auto& k : integration_keys())
    EXPECT_NE(markdown.find("`" + k.key + "`"), std::string::npos);
  EXPECT_THROW((void)catalogue_entry("mohr-coulomb"), Error);
}
