#include "material/reader.hpp"

#include <fmt/format.h>

#include <toml++/toml.h>
#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

namespace liquefy::material {
namespace {

/// Keys of the pre-registry continuum dialect: a case file that still uses one is told the
/// new spelling.
const std::map<std::string, std::string, std::less<>> kRenamedKeys{
    {"young_mpa", "young_modulus_mpa"},
    {"poisson", "poisson_ratio"},
    {"bulk_mpa", "bulk_modulus_mpa"},
    {"shear_mpa", "shear_modulus_mpa"},
    {"e0", "void_ratio"},
};

/// Initial-state keys people put in [material]: the state is not a parameter of the model.
const std::set<std::string, std::less<>> kStateKeys{"e0", "e", "void_ratio", "relative_density",
                                                    "p0_kpa"};

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& item : items) out += (out.empty() ? "" : ", ") + item;
  return out;
}

bool contains(const std::vector<std::string>& items, const std::string& key) {
  return std::find(items.begin(), items.end(), key) != items.end();
}

/// Every key of the table must belong to the model or to the caller; reported before any
/// value is looked at, so a typo is never hidden behind another message.
void check_unknown_keys(const io::TableReader& table, const ModelDescription& model,
                        std::span<const std::string_view> caller_keys) {
  const std::vector<std::string> model_keys = model.keys();
  std::vector<std::string> others(caller_keys.begin(), caller_keys.end());
  std::vector<std::string> known = model_keys;
  known.insert(known.end(), others.begin(), others.end());
  for (const std::string& key : table.keys()) {
    if (contains(known, key)) continue;
    ErrorContext context = table.context(key);
    context.allowed = fmt::format("keys of model \"{}\": {}", model.name, join(model_keys));
    if (!others.empty()) context.allowed += fmt::format("; of the entry: {}", join(others));
    std::vector<std::string> owners;
    for (const ModelDescription* other : model_descriptions()) {
      if (other != &model && contains(other->keys(), key)) {
        owners.push_back(fmt::format("\"{}\"", other->name));
      }
    }
    if (!owners.empty()) {
      throw input_error(fmt::format("'{}' is not a key of model \"{}\" (it is one of {})", key,
                                    model.name, join(owners)),
                        std::move(context));
    }
    const auto renamed = kRenamedKeys.find(key);
    if (kStateKeys.contains(key) &&
        !contains(known, renamed != kRenamedKeys.end() ? renamed->second : key)) {
      throw input_error(
          fmt::format("'{}' is the initial state, not a material parameter: the lab reads "
                      "void_ratio / relative_density / p0_kpa in [initial]",
                      key),
          std::move(context));
    }
    std::string suggestion;
    if (renamed != kRenamedKeys.end() && contains(known, renamed->second)) {
      suggestion = renamed->second;
    } else {
      suggestion = io::closest_match(key, known);
    }
    throw input_error(suggestion.empty()
                          ? std::string("unknown key")
                          : fmt::format("unknown key; did you mean '{}'?", suggestion),
                      std::move(context));
  }
}

/// The real-valued [integration] keys a material may recommend a default for.
double IntegrationOptions::*real_integration_key(std::string_view key) {
  static const std::map<std::string, double IntegrationOptions::*, std::less<>> keys{
      {"substep_tolerance", &IntegrationOptions::substep_tolerance},
      {"rotation_tolerance", &IntegrationOptions::rotation_tolerance},
      {"substep_floor_ratio", &IntegrationOptions::substep_floor_ratio},
      {"error_tolerance", &IntegrationOptions::error_tolerance},
      {"yield_tolerance", &IntegrationOptions::yield_tolerance},
      {"low_stress_ratio", &IntegrationOptions::low_stress_ratio},
  };
  const auto found = keys.find(key);
  if (found == keys.end()) {
    throw Error(ErrorKind::internal,
                fmt::format("'{}' is not a real-valued [integration] key", std::string(key)));
  }
  return found->second;
}

std::string model_of(const MaterialSpec& spec) {
  for (const auto& setting : spec.settings) {
    if (setting.key == "model") return setting.value;
  }
  return {};
}

const char* kernel_name(PlasticKernel kernel) {
  switch (kernel) {
    case PlasticKernel::cutting_plane:
      return "cutting_plane";
    case PlasticKernel::midpoint:
      return "midpoint";
    case PlasticKernel::relaxed_midpoint:
      return "relaxed_midpoint";
  }
  return "relaxed_midpoint";
}

const char* substepping_name(SubsteppingRule rule) {
  return rule == SubsteppingRule::error_controlled ? "error_controlled" : "pressure_rule";
}

}  // namespace

MaterialSpec read_material(io::TableReader table, std::optional<io::TableReader> integration,
                           std::span<const std::string_view> caller_keys) {
  std::vector<std::string> names;
  for (const ModelDescription* d : model_descriptions()) names.emplace_back(d->name);
  const std::string name = table.choice("model", names, "sanisand");
  const ModelDescription& description = *find_model_description(name);
  check_unknown_keys(table, description, caller_keys);

  ParameterReader keys(table, description);
  keys.resolve_setting("model", name);
  MaterialSpec spec;
  for_each_model([&](auto entry) {
    using Model = typename decltype(entry)::type;
    if (Model::description().name == name) spec.model = Model::read(keys, spec.label);
  });
  spec.resolved = keys.take_resolved();
  spec.settings = keys.take_settings();
  spec.warnings = keys.take_warnings();
  spec.integration_defaults = keys.take_integration_defaults();
  const MaterialSpec* materials[] = {&spec};
  ResolvedIntegration resolved = resolve_integration(std::move(integration), materials);
  spec.integration = resolved.options;
  spec.integration_sources = std::move(resolved.sources);
  return spec;
}

ResolvedIntegration resolve_integration(std::optional<io::TableReader> integration,
                                        std::span<const MaterialSpec* const> materials,
                                        const ErrorContext& where) {
  ResolvedIntegration out;
  for (const IntegrationKeyInfo& info : integration_keys()) {
    out.sources[info.key] = "library default";
  }
  const IntegrationOptions library;
  for (const MaterialSpec* material : materials) {
    for (const IntegrationDefault& recommended : material->integration_defaults) {
      if (integration && integration->has(recommended.key)) continue;
      double IntegrationOptions::*field = real_integration_key(recommended.key);
      // Every material of the same model must run with this value: one that recommends
      // nothing runs with the library's.
      for (const MaterialSpec* other : materials) {
        if (model_of(*other) != model_of(*material)) continue;
        double value = library.*field;
        std::string source = "the library default";
        for (const IntegrationDefault& d : other->integration_defaults) {
          if (d.key == recommended.key) {
            value = d.value;
            source = d.source;
          }
        }
        if (value != recommended.value) {
          ErrorContext context = integration ? integration->context(recommended.key) : where;
          context.key = "integration." + recommended.key;
          context.allowed = "a value for every material of the case";
          throw input_error(
              fmt::format("materials \"{}\" and \"{}\" need different [integration] {} ({:g} "
                          "from {}, {:g} from {}): set it in [integration]",
                          material->label, other->label, recommended.key, recommended.value,
                          recommended.source, value, source),
              std::move(context));
        }
      }
      out.options.*field = recommended.value;
      out.sources[recommended.key] = recommended.source;
    }
  }
  if (integration) {
    for (auto& [key, source] : out.sources) {
      if (integration->has(key)) source = "case";
    }
    out.options = read_integration(*integration, out.options);
  }
  return out;
}

MaterialSpec read_material(const toml::table& material, const toml::table* integration,
                           const std::string& source) {
  // Through TOML text and the case-file reader, so these tables get exactly the checks and
  // messages of a case file (numbers round-trip: toml++ writes the shortest exact form).
  toml::table root;
  root.insert("material", material);
  if (integration != nullptr) root.insert("integration", *integration);
  std::ostringstream text;
  text << toml::toml_formatter{root};
  io::CaseFile file = io::CaseFile::parse(text.str(), source, {});
  io::TableReader top = file.root();
  MaterialSpec spec = read_material(top.table("material"), top.optional_table("integration"));
  top.finish();
  return spec;
}

IntegrationOptions read_integration(io::TableReader t, const IntegrationOptions& base) {
  IntegrationOptions o = base;
  o.substep_tolerance =
      t.real("substep_tolerance", io::Range::positive().or_infinite(), o.substep_tolerance);
  o.yield_tolerance = t.real("yield_tolerance", io::Range::positive(), o.yield_tolerance);
  o.low_stress_ratio = t.real("low_stress_ratio", io::Range::positive(), o.low_stress_ratio);
  o.max_substeps = static_cast<int>(t.integer("max_substeps", 1, 1 << 30, o.max_substeps));
  o.max_iterations = static_cast<int>(t.integer("max_iterations", 1, 100000, o.max_iterations));
  o.substep_floor_ratio =
      t.real("substep_floor_ratio", io::Range::non_negative(), o.substep_floor_ratio);
  o.rotation_tolerance =
      t.real("rotation_tolerance", io::Range::positive().or_infinite(), o.rotation_tolerance);
  o.substepping = t.choice("substepping", {"pressure_rule", "error_controlled"},
                           substepping_name(o.substepping)) == "error_controlled"
                      ? SubsteppingRule::error_controlled
                      : SubsteppingRule::pressure_rule;
  o.error_tolerance = t.real("error_tolerance", io::Range::positive(), o.error_tolerance);
  const std::string kernel =
      t.choice("kernel", {"cutting_plane", "midpoint", "relaxed_midpoint"}, kernel_name(o.kernel));
  o.kernel = kernel == "cutting_plane" ? PlasticKernel::cutting_plane
             : kernel == "midpoint"    ? PlasticKernel::midpoint
                                       : PlasticKernel::relaxed_midpoint;
  // Only the ε_s and θ bounds may be infinite (inf switches that bound off).
  for (const char* key :
       {"yield_tolerance", "low_stress_ratio", "substep_floor_ratio", "error_tolerance"}) {
    if (t.has(key)) {
      const double value = t.real(key, io::Range::any());
      if (!std::isfinite(value)) {
        ErrorContext context = t.context(key);
        context.allowed = "a finite number";
        throw input_error("value out of range", std::move(context));
      }
    }
  }
  t.finish();
  return o;
}

std::vector<IntegrationKeyInfo> integration_keys() {
  const IntegrationOptions o;
  const auto g = [](double v) { return fmt::format("{:g}", v); };
  return {
      {"substep_tolerance", "> 0 (inf: no sub-stepping)", g(o.substep_tolerance),
       "ε_s: |Δσ_trial| ≤ ε_s max(p, p_floor) per sub-increment"},
      {"rotation_tolerance", "> 0 (inf: no rotation bound)", g(o.rotation_tolerance),
       "θ: the trial's move across the loading direction per sub-increment, in cone radii"},
      {"substep_floor_ratio", ">= 0", g(o.substep_floor_ratio),
       "pressure floor p_floor of the sub-stepping rule, as a ratio of p_at (0: none)"},
      {"substepping", "\"pressure_rule\", \"error_controlled\"", substepping_name(o.substepping),
       "how an increment is split: the pressure rule, or step doubling on a local error"},
      {"error_tolerance", "> 0", g(o.error_tolerance),
       "relative local error per sub-increment (error_controlled)"},
      {"kernel", "\"relaxed_midpoint\", \"midpoint\", \"cutting_plane\"", kernel_name(o.kernel),
       "plastic return of a sub-increment"},
      {"yield_tolerance", "> 0", g(o.yield_tolerance), "ε_f: |f|/p accepted by the return"},
      {"low_stress_ratio", "> 0", g(o.low_stress_ratio),
       "ε_m: low-stress cut-off p_min = ε_m p_at"},
      {"max_substeps", "integer in [1, 2^30]", fmt::format("{}", o.max_substeps),
       "cap on the sub-increments of one update"},
      {"max_iterations", "integer in [1, 100000]", fmt::format("{}", o.max_iterations),
       "return iterations before a sub-increment is halved"},
  };
}

nlohmann::json material_json(const MaterialSpec& spec) {
  nlohmann::json out = nlohmann::json::object();
  out["label"] = spec.label;
  nlohmann::json settings = nlohmann::json::object();
  for (const auto& s : spec.settings) {
    if (s.value == "true" || s.value == "false") {
      settings[s.key] = s.value == "true";
    } else {
      settings[s.key] = s.value;
    }
  }
  out["settings"] = settings;
  nlohmann::json parameters = nlohmann::json::object();
  for (const auto& r : spec.resolved) parameters[r.key] = {{"value", r.value}, {"unit", r.unit}};
  out["parameters"] = parameters;
  const IntegrationOptions& o = spec.integration;
  // JSON has no infinity: an infinite bound (switched off) is written as null.
  const auto number = [](double v) -> nlohmann::json {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
  };
  out["integration"] = {{"substep_tolerance", number(o.substep_tolerance)},
                        {"rotation_tolerance", number(o.rotation_tolerance)},
                        {"substep_floor_ratio", o.substep_floor_ratio},
                        {"substepping", substepping_name(o.substepping)},
                        {"error_tolerance", o.error_tolerance},
                        {"kernel", kernel_name(o.kernel)},
                        {"yield_tolerance", o.yield_tolerance},
                        {"low_stress_ratio", o.low_stress_ratio},
                        {"max_substeps", o.max_substeps},
                        {"max_iterations", o.max_iterations}};
  out["integration_source"] = spec.integration_sources;
  out["warnings"] = spec.warnings;
  return out;
}

}  // namespace liquefy::material
