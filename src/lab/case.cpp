#include "lab/case.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <map>

#include "core/error.hpp"
#include "material/reader.hpp"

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

double default_p_th(const material::MaterialModel& model) {
  if (const auto* params = std::get_if<material::SanisandParams>(&model)) {
    if (std::isfinite(params->p_th) && params->p_th > 0) return params->p_th;
  }
  return 10e3;  // spec 01 default
}

/// The smallest p the material reaches: SANISAND's low-stress cut-off p_min = ε_m p_at.
double low_stress_floor(const material::MaterialModel& model,
                        const material::IntegrationOptions& integration) {
  if (const auto* params = std::get_if<material::SanisandParams>(&model)) {
    return integration.low_stress_ratio * params->p_at;
  }
  return 0.0;
}

struct Initial {
  Sym3 stress;
  double void_ratio;
};

Initial read_initial(io::TableReader table, const material::MaterialModel& model,
                     std::vector<std::string>& warnings) {
  table.expect_keys({"p0_kpa", "sigma_v0_kpa", "sigma_h0_kpa", "void_ratio", "relative_density",
                     "e_min", "e_max"});
  const auto p0 = table.optional_real("p0_kpa", io::Range::positive());
  const auto sigma_v = table.optional_real("sigma_v0_kpa", io::Range::positive());
  const auto sigma_h = table.optional_real("sigma_h0_kpa", io::Range::positive());
  // Element tests on sands run between a few kPa and a few MPa of confinement.
  const io::Range usual_stress = io::Range::closed(1.0, 5000.0);
  const std::string outside = "far from the stresses sand element tests run at";
  if (p0) table.warn_outside("p0_kpa", *p0, usual_stress, outside);
  if (sigma_v) table.warn_outside("sigma_v0_kpa", *sigma_v, usual_stress, outside);
  if (sigma_h) table.warn_outside("sigma_h0_kpa", *sigma_h, usual_stress, outside);
  Initial initial{};
  if (p0 && !sigma_v && !sigma_h) {
    initial.stress = *p0 * kKpa * Sym3::Identity();
  } else if (!p0 && sigma_v && sigma_h) {
    initial.stress =
        tensor::from_components(*sigma_h * kKpa, *sigma_h * kKpa, *sigma_v * kKpa, 0, 0, 0);
  } else {
    throw keyed(table, p0 ? "p0_kpa" : "sigma_v0_kpa",
                "give the initial stress either as p0_kpa (isotropic) or as sigma_v0_kpa together "
                "with sigma_h0_kpa",
                "p0_kpa, or sigma_v0_kpa + sigma_h0_kpa");
  }
  const auto e0 = table.optional_real("void_ratio", io::Range::positive());
  const auto dr = table.optional_real("relative_density", io::Range::closed(0.0, 1.0));
  if (e0.has_value() == dr.has_value()) {
    throw keyed(table, "void_ratio", "give exactly one of void_ratio and relative_density",
                "void_ratio or relative_density (a fraction in [0, 1])");
  }
  // The density bounds: the model's (SANISAND's e_min, e_max), overridable here; a model
  // without them has none unless given, and then D_r cannot be used.
  const auto bound = [&](const std::string& key, double model_value) -> std::optional<double> {
    if (std::isfinite(model_value) && model_value > 0) {
      return table.real(key, io::Range::positive(), model_value);
    }
    return table.optional_real(key, io::Range::positive());
  };
  const auto* sanisand = std::get_if<material::SanisandParams>(&model);
  const auto e_min = bound("e_min", sanisand != nullptr ? sanisand->e_min : 0.0);
  const auto e_max = bound("e_max", sanisand != nullptr ? sanisand->e_max : 0.0);
  if (e_min && e_max && !(*e_max > *e_min)) {
    throw keyed(table, "e_max", "e_max must exceed e_min", fmt::format("> {}", *e_min));
  }
  if (dr && !(e_min && e_max)) {
    throw keyed(table, "relative_density",
                "relative_density needs e_min and e_max, which this material does not define",
                "void_ratio, or relative_density with e_min and e_max in [initial]");
  }
  initial.void_ratio = e0 ? *e0 : *e_max - *dr * (*e_max - *e_min);
  if (e0 && e_min && e_max) {
    // Legal but suspicious: denser than the densest or looser than the loosest state.
    const double relative_density = (*e_max - *e0) / (*e_max - *e_min);
    if (*e0 < *e_min || *e0 > *e_max) {
      warnings.push_back(fmt::format(
          "{}.void_ratio = {:g} is {} {} = {:g} (relative density {:.0f} %)", table.table_path(),
          *e0, *e0 < *e_min ? "below" : "above", *e0 < *e_min ? "e_min" : "e_max",
          *e0 < *e_min ? *e_min : *e_max, 100.0 * relative_density));
    }
  }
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
        throw keyed(table, key,
                    fmt::format("{}: '{}' conflicts with another ending or reversal "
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
    for (int i : free)
      names += std::string(names.empty() ? "" : ", ") + kComponents[static_cast<std::size_t>(i)];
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

/// The components a history table leaves out: held strain, held stress, or (undrained / equal
/// lateral strains) free and fixed by the constraints. The rows returned have zero targets.
std::vector<Condition> read_history_conditions(io::TableReader& table, const HistoryTable& history,
                                               Drainage drainage) {
  std::array<bool, 6> in_table{};
  for (const auto& column : history.columns)
    in_table[static_cast<std::size_t>(column.component)] = true;
  std::vector<std::string> names(kComponents.begin(), kComponents.end());
  auto listed = [&](const std::string& key) {
    std::array<bool, 6> marked{};
    for (const std::string& name : table.strings(key, {})) {
      const auto it = std::find(names.begin(), names.end(), name);
      if (it == names.end()) {
        throw keyed(table, key, fmt::format("'{}' is not a component", name),
                    "xx, yy, zz, xy, yz, xz", name);
      }
      const auto i = static_cast<std::size_t>(it - names.begin());
      if (in_table[i]) {
        throw keyed(table, key,
                    fmt::format("component {} is imposed by the history's column '{}'", name,
                                std::find_if(history.columns.begin(), history.columns.end(),
                                             [&](const HistoryColumn& c) {
                                               return c.component == static_cast<int>(i);
                                             })
                                    ->name),
                    "components the history file leaves out", name);
      }
      marked[i] = true;
    }
    return marked;
  };
  const std::array<bool, 6> hold_strain = listed("hold_strain");
  const std::array<bool, 6> hold_stress = listed("hold_stress");
  const bool equal_lateral = table.boolean("equal_lateral", false);
  const bool undrained = drainage == Drainage::undrained;
  std::vector<Condition> conditions;
  std::vector<std::string> free;
  for (std::size_t i = 0; i < 6; ++i) {
    if (in_table[i]) continue;
    if (hold_strain[i] && hold_stress[i]) {
      throw keyed(table, "hold_stress",
                  fmt::format("component {} is in both hold_strain and hold_stress", names[i]),
                  "each component in at most one of them");
    }
    const bool normal = i < 3;
    if (hold_strain[i] || (!hold_stress[i] && !normal)) {
      conditions.push_back(strain_component(static_cast<int>(i), 0.0));
    } else if (hold_stress[i] || !undrained) {
      conditions.push_back(stress_component(static_cast<int>(i), 0.0));
    } else {
      free.push_back(names[i]);
    }
  }
  if (undrained) conditions.push_back(constant_volume());
  if (equal_lateral) conditions.push_back(equal_lateral_strain());
  const std::size_t constraints = (undrained ? 1u : 0u) + (equal_lateral ? 1u : 0u);
  if (free.size() != constraints) {
    throw keyed(
        table, "drainage",
        fmt::format("{} normal component(s) left free ({}) but {} constraint(s) "
                    "(drainage = \"undrained\", equal_lateral = true) to determine them",
                    free.size(), free.empty() ? "none" : fmt::format("{}", fmt::join(free, ", ")),
                    constraints),
        "as many free normal components as constraints: hold the others with "
        "hold_strain or hold_stress",
        undrained ? "undrained" : "drained");
  }
  return conditions;
}

Stage read_stage(io::TableReader table, std::size_t index, const material::MaterialModel& model,
                 const Initial& initial) {
  Stage stage;
  stage.key = fmt::format("stage.{}", index);
  // Every key of every stage type: a typo is named before anything else is read.
  table.expect_keys({"type",
                     "drainage",
                     "r_u_threshold",
                     "liquefaction_p_ratio",
                     "p_th_kpa",
                     "target_sigma_v_kpa",
                     "stress_increment_kpa",
                     "steps",
                     "strain",
                     "stress_kpa",
                     "equal_lateral",
                     "stop",
                     "strain_increment",
                     "direction",
                     "max_cycles",
                     "max_strain",
                     "max_steps",
                     "target_axial_strain",
                     "target_q_kpa",
                     "q_amplitude_kpa",
                     "q_compression_kpa",
                     "q_extension_kpa",
                     "axial_strain_amplitude",
                     "target_shear_strain",
                     "csr",
                     "tau_amplitude_kpa",
                     "shear_strain_amplitude",
                     "file",
                     "time",
                     "columns",
                     "hold_strain",
                     "hold_stress",
                     "substeps",
                     "time_increment",
                     "amplitude_criteria",
                     "double_amplitude_criteria",
                     "gamma_sf_criteria"});
  const std::string type = table.choice(
      "type", {"triaxial", "simple_shear", "torsional", "reconsolidation", "general", "history"});
  const std::map<std::string, StageType> types{
      {"triaxial", StageType::triaxial},   {"simple_shear", StageType::simple_shear},
      {"torsional", StageType::torsional}, {"reconsolidation", StageType::reconsolidation},
      {"general", StageType::general},     {"history", StageType::history}};
  stage.type = types.at(type);
  const std::string default_drainage =
      stage.type == StageType::simple_shear || stage.type == StageType::torsional ? "undrained"
                                                                                  : "drained";
  stage.drainage =
      table.choice("drainage", {"drained", "undrained"}, default_drainage) == "undrained"
          ? Drainage::undrained
          : Drainage::drained;
  stage.metrics.ru_threshold = table.real("r_u_threshold", io::Range::open(0.0, 1.0), 0.98);
  stage.metrics.p_ratio_threshold =
      table.real("liquefaction_p_ratio", io::Range::half_open(0.0, 1.0), 0.01);
  stage.metrics.p_th =
      table.real("p_th_kpa", io::Range::positive(), default_p_th(model) / kKpa) * kKpa;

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
  if (stage.type == StageType::history) {
    const bool time_given = table.has("time");
    const std::string time = table.string("time", "time");
    const std::vector<std::string> columns = table.strings("columns", {});
    const std::filesystem::path file = table.path("file");
    if (!file.empty()) {
      stage.history = std::make_shared<const HistoryTable>(
          read_history_csv(file, stage.key + ".file", time, time_given, columns));
      stage.conditions = read_history_conditions(table, *stage.history, stage.drainage);
    }
    stage.substeps = table.integer("substeps", 1, 1'000'000'000, 1);
    stage.time_increment = table.optional_real("time_increment", io::Range::positive());
    if (auto stop = table.optional_table("stop")) {
      stop->expect_keys({"r_u", "l"});
      stage.stop.ru = stop->optional_real("r_u", io::Range::positive());
      stage.stop.l = stop->optional_real("l", io::Range::positive());
      stop->finish();
    }
    table.finish();
    if (stage.history) {
      try {
        std::vector<Condition> all;
        for (const auto& column : stage.history->columns) {
          all.push_back(column.on == On::strain ? strain_component(column.component, 0.0)
                                                : stress_component(column.component, 0.0));
        }
        all.insert(all.end(), stage.conditions.begin(), stage.conditions.end());
        (void)StepControl(all);
      } catch (const Error& e) {
        throw keyed(table, "file", e.message(), e.context().allowed, e.context().value);
      }
    }
    return stage;
  }
  if (stage.type == StageType::general) {
    stage.steps = table.integer("steps", 1, 1'000'000'000);
    stage.conditions = read_general_conditions(table, stage.drainage);
    if (auto stop = table.optional_table("stop")) {
      stop->expect_keys({"r_u", "l"});
      stage.stop.ru = stop->optional_real("r_u", io::Range::positive());
      stage.stop.l = stop->optional_real("l", io::Range::positive());
      stop->finish();
    }
    table.finish();
    return stage;
  }

  const bool triaxial = stage.type == StageType::triaxial;
  // Strains are fractions (0.01 = 1 %); an increment above 1 % per step is no element test.
  stage.strain_increment = table.real("strain_increment", io::Range{0.0, 1e-2, true, false}, 1e-5);
  const std::string direction =
      table.choice("direction",
                   triaxial ? std::vector<std::string>{"compression", "extension"}
                            : std::vector<std::string>{"positive", "negative"},
                   triaxial ? "compression" : "positive");
  stage.negative_first = direction == "extension" || direction == "negative";
  stage.max_cycles = static_cast<int>(table.integer("max_cycles", 1, 1'000'000, 40));
  stage.max_strain = table.real("max_strain", io::Range{0.0, 1.0, true, false}, 0.5);
  stage.max_steps = table.integer("max_steps", 1, 2'000'000'000, 20'000'000);

  const std::string what = fmt::format("{} ({})", stage.key, type);
  if (triaxial) {
    const int rule = one_of(table,
                            {{"target_axial_strain", "target_q_kpa"},
                             {"q_amplitude_kpa", "q_compression_kpa", "q_extension_kpa"},
                             {"axial_strain_amplitude"}},
                            what);
    if (rule == 0) {
      stage.target_strain =
          table.optional_real("target_axial_strain", io::Range{0.0, 1.0, true, false});
      if (auto q = table.optional_real("target_q_kpa", io::Range::any()))
        stage.target_q = *q * kKpa;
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
      stage.strain_amplitude =
          table.real("axial_strain_amplitude", io::Range{0.0, 1.0, true, false});
    }
  } else {
    const int rule = one_of(
        table,
        {{"target_shear_strain"}, {"csr"}, {"tau_amplitude_kpa"}, {"shear_strain_amplitude"}},
        what);
    if (rule == 0) {
      stage.target_strain = table.real("target_shear_strain", io::Range{0.0, 1.0, true, false});
    }
    // CSR = τ_cyc / σ'_v0 (or p'_0): above 1 the soil cannot carry the shear at all.
    if (rule == 1) stage.csr = table.real("csr", io::Range{0.0, 1.0, true, false});
    if (rule == 2) {
      const double tau = table.real("tau_amplitude_kpa", io::Range::positive()) * kKpa;
      stage.reverse_high = tau;
      stage.reverse_low = -tau;
    }
    if (rule == 3) {
      stage.strain_amplitude =
          table.real("shear_strain_amplitude", io::Range{0.0, 1.0, true, false});
    }
  }
  if (auto stop = table.optional_table("stop")) {
    stop->expect_keys({"gamma_sa", "gamma_da", "r_u", "l", "axial_strain", "at_half_cycle_end"});
    stage.stop.gamma_sa = stop->optional_real("gamma_sa", io::Range::positive());
    stage.stop.gamma_da = stop->optional_real("gamma_da", io::Range::positive());
    stage.stop.ru = stop->optional_real("r_u", io::Range::positive());
    stage.stop.l = stop->optional_real("l", io::Range::positive());
    stage.stop.axial_strain = stop->optional_real("axial_strain", io::Range::positive());
    stage.stop.at_half_cycle_end = stop->boolean("at_half_cycle_end", false);
    stop->finish();
  }
  auto& metrics = stage.metrics;
  metrics.amplitude_criteria =
      table.reals("amplitude_criteria", io::Range::positive(), metrics.amplitude_criteria);
  metrics.double_amplitude_criteria = table.reals(
      "double_amplitude_criteria", io::Range::positive(), metrics.double_amplitude_criteria);
  metrics.gamma_sf_criteria =
      table.reals("gamma_sf_criteria", io::Range::positive(), metrics.gamma_sf_criteria);
  table.finish();
  return stage;
}

}  // namespace

LabCase read_lab_case(io::TableReader& root) {
  LabCase lab_case{
      {material::LinearElasticParams{1, 1}, Sym3::Zero(), 0.7, {}, {}, {}}, {}, {}, {}};
  // The runner's keys (command, [reduced], [[check]]) and the lab's.
  root.expect_keys({"command", "reduced", "check", "title", "sweep", "material", "initial",
                    "integration", "solver", "output", "iso_error", "stage"});
  (void)root.string("title", "");
  if (auto sweep = root.optional_table("sweep")) sweep->accept_all();
  LabTest& test = lab_case.test;
  lab_case.material =
      material::read_material(root.table("material"), root.optional_table("integration"));
  root.table("material").finish();
  test.model = lab_case.material.model;
  test.integration = lab_case.material.integration;
  lab_case.model_label = lab_case.material.label;
  lab_case.warnings = lab_case.material.warnings;
  const Initial initial = read_initial(root.table("initial"), test.model, lab_case.warnings);
  test.initial_stress = initial.stress;
  test.initial_void_ratio = initial.void_ratio;

  if (auto solver = root.optional_table("solver")) {
    solver->expect_keys(
        {"relative_tolerance", "absolute_tolerance_pa", "max_iterations", "loose_tolerance"});
    auto& s = test.solver;
    s.relative_tolerance =
        solver->real("relative_tolerance", io::Range::positive(), s.relative_tolerance);
    s.absolute_tolerance =
        solver->real("absolute_tolerance_pa", io::Range::positive(), s.absolute_tolerance);
    s.max_iterations =
        static_cast<int>(solver->integer("max_iterations", 2, 10000, s.max_iterations));
    s.loose_tolerance = solver->real("loose_tolerance", io::Range::positive(), s.loose_tolerance);
    solver->finish();
  }
  if (auto output = root.optional_table("output")) {
    // The defaults (by change) hold only when [output] sets none of the criteria: a criterion
    // given replaces them, so `every = 10` alone keeps every 10th step and the events.
    output->expect_keys({"every", "strain_change", "stress_change_kpa"});
    if (output->has("every") || output->has("strain_change") || output->has("stress_change_kpa")) {
      lab_case.output.every = output->integer("every", 0, 1'000'000'000, 0);
      lab_case.output.strain_change = output->real("strain_change", io::Range::non_negative(), 0.0);
      lab_case.output.stress_change =
          output->real("stress_change_kpa", io::Range::non_negative(), 0.0) * 1e3;
    }
    output->finish();
  }
  if (auto iso = root.optional_table("iso_error")) {
    iso->expect_keys({"max_strain", "points", "reference_increment"});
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
    test.stages.back().metrics.p_floor = low_stress_floor(test.model, test.integration);
  }
  return lab_case;
}

}  // namespace liquefy::lab
