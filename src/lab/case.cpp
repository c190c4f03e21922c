#include "lab/case.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <map>

#include "core/error.hpp"
#include "material/sanisand_table.hpp"

namespace liquefy::lab {
namespace {

constexpr double kKpa = 1e3;
constexpr std::array<const char*, 6> kComponents{"xx", "yy", "zz", "xy", "yz", "xz"};

Error keyed(io::TableReader& table, const std::string& key, std::string message,
            std::string allowed = {}, std::string value = {}) {
  ErrorContext context = table.context(key);
  if (!allowed.empty()) context.allowed = std::move(allowed);
  if (!value.empty()) context.value = std::move(value);
  return input_error(std::move(message), std::move(context));
}

material::MaterialModel read_linear_elastic(io::TableReader& table, std::string* label) {
  if (label) *label = "linear_elastic";
  if (table.has("young_modulus_mpa") || table.has("poisson_ratio")) {
    const double young = table.real("young_modulus_mpa", io::Range::positive());
    const double nu = table.real("poisson_ratio", io::Range::open(-1.0, 0.5));
    table.finish();
    return material::LinearElasticParams::from_young(young * 1e6, nu);
  }
  const double bulk = table.real("bulk_modulus_mpa", io::Range::positive());
  const double shear = table.real("shear_modulus_mpa", io::Range::positive());
  table.finish();
  return material::LinearElasticParams::from_moduli(bulk * 1e6, shear * 1e6);
}

material::MaterialModel read_sanisand(io::TableReader& table, std::vector<std::string>* warnings,
                                      std::string* label) {
  std::vector<std::string> presets;
  for (const auto& preset : material::sanisand_presets()) presets.emplace_back(preset.name);
  const std::string preset = table.choice("preset", presets);
  material::SanisandSwitches switches;
  if (table.has("sf")) switches.sf = table.boolean("sf");
  if (table.has("overshooting")) switches.overshooting = table.boolean("overshooting");

  std::vector<std::string> parameter_keys;
  for (const auto& info : material::sanisand_parameters()) parameter_keys.emplace_back(info.key);
  std::map<std::string, double> overrides;
  for (const std::string& key : table.keys()) {
    if (key == "model" || key == "preset" || key == "sf" || key == "overshooting") continue;
    if (material::find_sanisand_parameter(key) == nullptr) {
      const std::string suggestion = io::closest_match(key, parameter_keys);
      throw keyed(table, key,
                  suggestion.empty()
                      ? fmt::format("unknown SANISAND parameter '{}'", key)
                      : fmt::format("unknown SANISAND parameter '{}' (did you mean '{}'?)", key,
                                    suggestion),
                  "a parameter key of `liquefy presets " + preset + "`", key);
    }
    overrides[key] = table.real(key, io::Range::any());
  }
  table.finish();
  material::SanisandParams params;
  try {
    params = material::sanisand_from_table(preset, overrides, switches, warnings);
  } catch (const Error& e) {
    ErrorContext context = table.context(e.context().key.empty() ? "preset" : e.context().key);
    context.value = e.context().value;
    context.allowed = e.context().allowed;
    throw Error(e.kind(), e.message(), context);
  }
  if (label) {
    *label = fmt::format("{} ({})", params.sf ? "sanisand-sf" : "sanisand", preset);
  }
  return params;
}

double default_p_th(const material::MaterialModel& model) {
  if (const auto* params = std::get_if<material::SanisandParams>(&model)) {
    if (std::isfinite(params->p_th) && params->p_th > 0) return params->p_th;
  }
  return 10e3;  // spec 01 default
}

struct Initial {
  Sym3 stress;
  double void_ratio;
};

Initial read_initial(io::TableReader table, const material::MaterialModel& model) {
  const auto p0 = table.optional_real("p0_kpa", io::Range::positive());
  const auto sigma_v = table.optional_real("sigma_v0_kpa", io::Range::positive());
  const auto sigma_h = table.optional_real("sigma_h0_kpa", io::Range::positive());
  Initial initial{};
  if (p0 && !sigma_v && !sigma_h) {
    initial.stress = *p0 * kKpa * Sym3::Identity();
  } else if (!p0 && sigma_v && sigma_h) {
    initial.stress = tensor::from_components(*sigma_h * kKpa, *sigma_h * kKpa, *sigma_v * kKpa, 0, 0, 0);
  } else {
    throw keyed(table, p0 ? "p0_kpa" : "sigma_v0_kpa",
                "give the initial stress either as p0_kpa (isotropic) or as sigma_v0_kpa together "
                "with sigma_h0_kpa",
                "p0_kpa, or sigma_v0_kpa + sigma_h0_kpa");
  }
  const auto e0 = table.optional_real("void_ratio", io::Range::positive());
  const auto dr = table.optional_real("relative_density", io::Range::closed(0.0, 1.0));
  double e_min = 0.0, e_max = 0.0;
  if (const auto* params = std::get_if<material::SanisandParams>(&model)) {
    e_min = params->e_min;
    e_max = params->e_max;
  }
  e_min = table.real("e_min", io::Range::positive(), e_min > 0 ? e_min : 0.5);
  e_max = table.real("e_max", io::Range::positive(), e_max > 0 ? e_max : 0.9);
  if (e0.has_value() == dr.has_value()) {
    throw keyed(table, "void_ratio", "give exactly one of void_ratio and relative_density",
                "void_ratio or relative_density (a fraction in [0, 1])");
  }
  if (!(e_max > e_min)) {
    throw keyed(table, "e_max", "e_max must exceed e_min", fmt::format("> {}", e_min));
  }
  initial.void_ratio = e0 ? *e0 : e_max - *dr * (e_max - e_min);
  table.finish();
  return initial;
}

/// Exactly one of the named optional groups must be present; returns its index.
int one_of(io::TableReader& table, const std::vector<std::vector<std::string>>& groups,
           const std::string& what) {
  int found = -1;
  std::string all;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    for (const auto& key : groups[g]) {
      all += (all.empty() ? "" : ", ") + key;
      if (!table.has(key)) continue;
      if (found >= 0 && found != static_cast<int>(g)) {
        throw keyed(table, key, fmt::format("{}: '{}' conflicts with another ending or reversal "
                                            "rule given in the same stage",
                                            what, key),
                    "one of: " + all);
      }
      found = static_cast<int>(g);
    }
  }
  if (found < 0) {
    throw keyed(table, "type", fmt::format("{} needs an ending or a reversal rule", what),
                "one of: " + all);
  }
  return found;
}

std::vector<Condition> read_general_conditions(io::TableReader& table, Drainage drainage) {
  auto strain = table.optional_table("strain");
  auto stress = table.optional_table("stress_kpa");
  const bool equal_lateral = table.boolean("equal_lateral", false);
  std::vector<Condition> conditions;
  std::vector<int> free;
  for (int i = 0; i < 6; ++i) {
    const std::string name = kComponents[static_cast<std::size_t>(i)];
    const bool on_strain = strain && strain->has(name);
    const bool on_stress = stress && stress->has(name);
    if (on_strain && on_stress) {
      throw keyed(*stress, name,
                  fmt::format("component {} is both strain- and stress-controlled", name),
                  "each component in at most one of [strain] and [stress_kpa]");
    }
    if (on_strain) {
      conditions.push_back(strain_component(i, strain->real(name, io::Range::any())));
    } else if (on_stress) {
      conditions.push_back(stress_component(i, stress->real(name, io::Range::any()) * kKpa));
    } else {
      free.push_back(i);
    }
  }
  if (strain) strain->finish();
  if (stress) stress->finish();
  const bool undrained = drainage == Drainage::undrained;
  if (undrained) {
    const bool normal_free = std::any_of(free.begin(), free.end(), [](int i) { return i < 3; });
    if (!normal_free) {
      throw keyed(table, "drainage",
                  "an undrained (constant-volume) stage needs a normal strain left free for "
                  "Δεv = 0, but xx, yy and zz are all prescribed",
                  "leave one of strain/stress_kpa xx, yy, zz out", "undrained");
    }
    conditions.push_back(constant_volume());
  }
  if (equal_lateral) conditions.push_back(equal_lateral_strain());
  const std::size_t constraints = (undrained ? 1u : 0u) + (equal_lateral ? 1u : 0u);
  if (free.size() != constraints) {
    std::string names;
    for (int i : free) names += std::string(names.empty() ? "" : ", ") + kComponents[static_cast<std::size_t>(i)];
    throw keyed(table, "strain",
                fmt::format("{} component(s) left free ({}) but {} constraint(s) "
                            "(drainage = \"undrained\", equal_lateral = true) to determine them",
                            free.size(), names.empty() ? "none" : names, constraints),
                "every component controlled once, or left free for a constraint");
  }
  try {
    (void)StepControl(conditions);
  } catch (const Error& e) {
    throw keyed(table, "strain", e.message(), e.context().allowed, e.context().value);
  }
  return conditions;
}

Stage read_stage(io::TableReader table, std::size_t index, const material::MaterialModel& model,
                 const Initial& initial) {
  Stage stage;
  stage.key = fmt::format("stage.{}", index);
  const std::string type = table.choice(
      "type", {"triaxial", "simple_shear", "torsional", "reconsolidation", "general"});
  const std::map<std::string, StageType> types{{"triaxial", StageType::triaxial},
                                               {"simple_shear", StageType::simple_shear},
                                               {"torsional", StageType::torsional},
                                               {"reconsolidation", StageType::reconsolidation},
                                               {"general", StageType::general}};
  stage.type = types.at(type);
  const std::string default_drainage =
      stage.type == StageType::simple_shear || stage.type == StageType::torsional ? "undrained"
                                                                                  : "drained";
  stage.drainage = table.choice("drainage", {"drained", "undrained"}, default_drainage) == "undrained"
                       ? Drainage::undrained
                       : Drainage::drained;
  stage.metrics.ru_threshold = table.real("ru_threshold", io::Range::half_open(0.0, 1.0) , 0.98);
  stage.metrics.p_ratio_threshold =
      table.real("liquefaction_p_ratio", io::Range::half_open(0.0, 1.0), 0.01);
  stage.metrics.p_th = table.real("p_th_kpa", io::Range::positive(), default_p_th(model) / kKpa) * kKpa;

  if (stage.type == StageType::reconsolidation) {
    if (stage.drainage == Drainage::undrained) {
      throw keyed(table, "drainage", "a re-consolidation stage is drained", "drained", "undrained");
    }
    stage.target_sigma_v =
        table.real("target_sigma_v_kpa", io::Range::positive(), initial.stress(2, 2) / kKpa) * kKpa;
    stage.stress_increment = table.real("stress_increment_kpa", io::Range::positive(), 0.5) * kKpa;
    table.finish();
    return stage;
  }
  if (stage.type == StageType::general) {
    stage.steps = table.integer("steps", 1, 1'000'000'000);
    stage.conditions = read_general_conditions(table, stage.drainage);
    if (auto stop = table.optional_table("stop")) {
      stage.stop.ru = stop->optional_real("ru", io::Range::positive());
      stage.stop.l = stop->optional_real("l", io::Range::positive());
      stop->finish();
    }
    table.finish();
    return stage;
  }

  const bool triaxial = stage.type == StageType::triaxial;
  stage.strain_increment = table.real("strain_increment", io::Range::positive(), 1e-5);
  const std::string direction =
      table.choice("direction", triaxial ? std::vector<std::string>{"compression", "extension"}
                                         : std::vector<std::string>{"positive", "negative"},
                   triaxial ? "compression" : "positive");
  stage.negative_first = direction == "extension" || direction == "negative";
  stage.max_cycles = static_cast<int>(table.integer("max_cycles", 1, 1'000'000, 40));
  stage.max_strain = table.real("max_strain", io::Range::positive(), 0.5);
  stage.max_steps = table.integer("max_steps", 1, 2'000'000'000, 20'000'000);

  const std::string what = fmt::format("{} ({})", stage.key, type);
  if (triaxial) {
    const int rule = one_of(table,
                            {{"target_axial_strain", "target_q_kpa"},
                             {"q_amplitude_kpa", "q_compression_kpa", "q_extension_kpa"},
                             {"axial_strain_amplitude"}},
                            what);
    if (rule == 0) {
      stage.target_strain = table.optional_real("target_axial_strain", io::Range::positive());
      if (auto q = table.optional_real("target_q_kpa", io::Range::any())) stage.target_q = *q * kKpa;
    } else if (rule == 1) {
      const auto amplitude = table.optional_real("q_amplitude_kpa", io::Range::positive());
      const auto compression = table.optional_real("q_compression_kpa", io::Range::positive());
      const auto extension = table.optional_real("q_extension_kpa", io::Range::positive());
      if (amplitude && (compression || extension)) {
        throw keyed(table, "q_amplitude_kpa",
                    "give q_amplitude_kpa or q_compression_kpa + q_extension_kpa, not both");
      }
      if (!amplitude && !(compression && extension)) {
        throw keyed(table, compression ? "q_extension_kpa" : "q_compression_kpa",
                    "separate amplitudes need both q_compression_kpa and q_extension_kpa");
      }
      stage.reverse_high = (amplitude ? *amplitude : *compression) * kKpa;
      stage.reverse_low = -(amplitude ? *amplitude : *extension) * kKpa;
    } else {
      stage.strain_amplitude = table.real("axial_strain_amplitude", io::Range::positive());
    }
  } else {
    const int rule = one_of(table,
                            {{"target_shear_strain"}, {"csr"}, {"tau_amplitude_kpa"},
                             {"shear_strain_amplitude"}},
                            what);
    if (rule == 0) stage.target_strain = table.real("target_shear_strain", io::Range::positive());
    if (rule == 1) stage.csr = table.real("csr", io::Range::positive());
    if (rule == 2) {
      const double tau = table.real("tau_amplitude_kpa", io::Range::positive()) * kKpa;
      stage.reverse_high = tau;
      stage.reverse_low = -tau;
    }
    if (rule == 3) stage.strain_amplitude = table.real("shear_strain_amplitude", io::Range::positive());
  }
  if (auto stop = table.optional_table("stop")) {
    stage.stop.gamma_sa = stop->optional_real("gamma_sa", io::Range::positive());
    stage.stop.ru = stop->optional_real("ru", io::Range::positive());
    stage.stop.l = stop->optional_real("l", io::Range::positive());
    stage.stop.axial_strain = stop->optional_real("axial_strain", io::Range::positive());
    stop->finish();
  }
  table.finish();
  return stage;
}

}  // namespace

material::MaterialModel read_material(io::TableReader table, std::vector<std::string>* warnings,
                                      std::string* label) {
  const std::string model = table.choice("model", {"sanisand", "linear_elastic"}, "sanisand");
  if (model == "linear_elastic") return read_linear_elastic(table, label);
  return read_sanisand(table, warnings, label);
}

LabCase read_lab_case(io::TableReader& root) {
  LabCase lab_case{{material::LinearElasticParams{1, 1}, Sym3::Zero(), 0.7, {}, {}, {}}, {}, {}, {}};
  (void)root.string("title", "");
  if (auto sweep = root.optional_table("sweep")) sweep->accept_all();
  LabTest& test = lab_case.test;
  test.model = read_material(root.table("material"), &lab_case.warnings, &lab_case.model_label);
  const Initial initial = read_initial(root.table("initial"), test.model);
  test.initial_stress = initial.stress;
  test.initial_void_ratio = initial.void_ratio;

  if (auto integration = root.optional_table("integration")) {
    auto& o = test.integration;
    o.substep_tolerance = integration->real("substep_tolerance", io::Range::positive(), o.substep_tolerance);
    o.yield_tolerance = integration->real("yield_tolerance", io::Range::positive(), o.yield_tolerance);
    o.low_stress_ratio = integration->real("low_stress_ratio", io::Range::positive(), o.low_stress_ratio);
    o.max_substeps = static_cast<int>(integration->integer("max_substeps", 1, 1 << 30, o.max_substeps));
    o.max_iterations = static_cast<int>(integration->integer("max_iterations", 1, 100000, o.max_iterations));
    o.substep_floor_ratio =
        integration->real("substep_floor_ratio", io::Range::non_negative(), o.substep_floor_ratio);
    o.rotation_tolerance =
        integration->real("rotation_tolerance", io::Range::positive(), o.rotation_tolerance);
    o.substepping = integration->choice("substepping", {"pressure_rule", "error_controlled"},
                                        "pressure_rule") == "error_controlled"
                        ? material::SubsteppingRule::error_controlled
                        : material::SubsteppingRule::pressure_rule;
    o.error_tolerance = integration->real("error_tolerance", io::Range::positive(), o.error_tolerance);
    // The default follows IntegrationOptions, so a case without the key gets the library's.
    const auto kernel_name = [](material::PlasticKernel kernel) {
      switch (kernel) {
        case material::PlasticKernel::cutting_plane: return "cutting_plane";
        case material::PlasticKernel::midpoint: return "midpoint";
        case material::PlasticKernel::relaxed_midpoint: return "relaxed_midpoint";
      }
      return "midpoint";
    };
    const std::string kernel = integration->choice(
        "kernel", {"cutting_plane", "midpoint", "relaxed_midpoint"}, kernel_name(o.kernel));
    o.kernel = kernel == "cutting_plane" ? material::PlasticKernel::cutting_plane
               : kernel == "midpoint"    ? material::PlasticKernel::midpoint
                                         : material::PlasticKernel::relaxed_midpoint;
    integration->finish();
  }
  if (auto solver = root.optional_table("solver")) {
    auto& s = test.solver;
    s.relative_tolerance = solver->real("relative_tolerance", io::Range::positive(), s.relative_tolerance);
    s.absolute_tolerance = solver->real("absolute_tolerance_pa", io::Range::positive(), s.absolute_tolerance);
    s.max_iterations = static_cast<int>(solver->integer("max_iterations", 2, 10000, s.max_iterations));
    s.loose_tolerance = solver->real("loose_tolerance", io::Range::positive(), s.loose_tolerance);
    solver->finish();
  }
  if (auto output = root.optional_table("output")) {
    lab_case.output.every = output->integer("every", 1, 1'000'000'000, 1);
    output->finish();
  }
  if (auto iso = root.optional_table("iso_error")) {
    IsoErrorOptions options;
    options.max_strain = iso->real("max_strain", io::Range::positive(), options.max_strain);
    options.points = static_cast<int>(iso->integer("points", 2, 401, options.points));
    options.reference_increment =
        iso->real("reference_increment", io::Range::positive(), options.reference_increment);
    iso->finish();
    lab_case.iso_error = options;
  }
  auto stages = root.tables("stage", true);
  for (std::size_t i = 0; i < stages.size(); ++i) {
    test.stages.push_back(read_stage(stages[i], i, test.model, initial));
  }
  return lab_case;
}

}  // namespace liquefy::lab
