// Case files → tests, the results contract, bad input naming its key, sweep determinism.
#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.hpp"
#include "lab/case.hpp"
#include "lab/output.hpp"
#include "lab/sweep.hpp"

namespace liquefy::lab {
namespace {

namespace fs = std::filesystem;

const std::string kElastic = R"(
[material]
model = "linear_elastic"
bulk_modulus_mpa = 80
shear_modulus_mpa = 45
[initial]
sigma_v0_kpa = 102
sigma_h0_kpa = 51
void_ratio = 0.6
)";

const std::string kDss = R"(
[material]
preset = "ottawa-f65"
sf = true
[initial]
sigma_v0_kpa = 102
sigma_h0_kpa = 51
void_ratio = 0.5836
[[stage]]
type = "simple_shear"
drainage = "undrained"
strain_increment = 1e-4
csr = 0.2
max_cycles = 3
)";

LabCase parse(const std::string& text, const std::vector<std::string>& overrides = {}) {
  io::CaseFile file = io::CaseFile::parse(text, "case.toml", overrides);
  auto root = file.root();
  LabCase c = read_lab_case(root);
  root.finish();
  return c;
}

/// The input error a case raises, or a failure.
Error input_failure(const std::string& text, const std::vector<std::string>& overrides = {}) {
  try {
    (void)parse(text, overrides);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::input) << e.what();
    return e;
  }
  ADD_FAILURE() << "accepted:\n" << text;
  return Error(ErrorKind::internal, "accepted");
}

fs::path fresh_dir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("liquefy_test_lab_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir;
}

std::string read(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(LabCase, ReadsAnAnisotropicInitialStateAndAStage) {
  const LabCase c = parse(kElastic + R"(
[[stage]]
type = "triaxial"
drainage = "undrained"
q_compression_kpa = 30
q_extension_kpa = 20
max_cycles = 4
stop = { r_u = 0.9 }
)");
  EXPECT_DOUBLE_EQ(c.test.initial_stress(2, 2), 102e3);
  EXPECT_DOUBLE_EQ(c.test.initial_stress(0, 0), 51e3);
  ASSERT_EQ(c.test.stages.size(), 1u);
  const Stage& s = c.test.stages[0];
  EXPECT_EQ(s.drainage, Drainage::undrained);
  EXPECT_DOUBLE_EQ(*s.reverse_high, 30e3);
  EXPECT_DOUBLE_EQ(*s.reverse_low, -20e3);
  EXPECT_DOUBLE_EQ(*s.stop.ru, 0.9);
  EXPECT_EQ(s.max_cycles, 4);
}

// The cycle-metric keys of a cyclic stage reach the stage (criteria levels, stop on γ_DA, stop at
// the end of the half-cycle), and a typo among them is named.
TEST(LabCase, ReadsTheCycleMetricKeysOfAStage) {
  const LabCase c = parse(kDss + R"(
amplitude_criteria = [0.02]
double_amplitude_criteria = [0.07, 0.1]
gamma_sf_criteria = [0.06]
stop = { gamma_da = 0.07, l = 0.6, at_half_cycle_end = true }
)");
  const Stage& s = c.test.stages.at(0);
  EXPECT_EQ(s.metrics.amplitude_criteria, (std::vector<double>{0.02}));
  EXPECT_EQ(s.metrics.double_amplitude_criteria, (std::vector<double>{0.07, 0.1}));
  EXPECT_EQ(s.metrics.gamma_sf_criteria, (std::vector<double>{0.06}));
  EXPECT_DOUBLE_EQ(*s.stop.gamma_da, 0.07);
  EXPECT_DOUBLE_EQ(*s.stop.l, 0.6);
  EXPECT_TRUE(s.stop.at_half_cycle_end);
  const Error e = input_failure(kDss + "gamma_sf_criterion = [0.06]\n");
  EXPECT_NE(std::string(e.what()).find("gamma_sf_criterion"), std::string::npos) << e.what();
}

// Keys left out of [integration] take the library's defaults (IntegrationOptions{}), not values
// of the reader's own; the former default stays reachable by its keys.
TEST(LabCase, IntegrationDefaultsFollowTheLibrary) {
  const material::IntegrationOptions library{};
  for (const std::string& table :
       {std::string(), std::string("[integration]\nmax_substeps = 1024\n")}) {
    const LabCase c = parse(kDss + table);
    EXPECT_EQ(c.test.integration.kernel, library.kernel) << table;
    EXPECT_EQ(c.test.integration.substep_tolerance, library.substep_tolerance) << table;
    EXPECT_EQ(c.test.integration.substep_floor_ratio, library.substep_floor_ratio) << table;
    EXPECT_EQ(c.test.integration.rotation_tolerance, library.rotation_tolerance) << table;
  }
  const LabCase midpoint_3e3 = parse(kDss + R"(
[integration]
substep_tolerance = 3e-3
rotation_tolerance = inf
)");
  EXPECT_EQ(midpoint_3e3.test.integration.substep_tolerance, 3e-3);
  EXPECT_EQ(midpoint_3e3.test.integration.rotation_tolerance,
            std::numeric_limits<double>::infinity());
  const LabCase rotation = parse(kDss + "[integration]\nrotation_tolerance = 0.02\n");
  EXPECT_EQ(rotation.test.integration.rotation_tolerance, 0.02);
  const LabCase former = parse(kDss + R"(
[integration]
kernel = "cutting_plane"
substep_tolerance = 1e-3
substep_floor_ratio = 0.03
)");
  EXPECT_EQ(former.test.integration.kernel, material::PlasticKernel::cutting_plane);
  EXPECT_EQ(former.test.integration.substep_tolerance, 1e-3);
  EXPECT_EQ(former.test.integration.substep_floor_ratio, 0.03);
}

TEST(LabCase, RelativeDensityUsesThePresetVoidRatioBounds) {
  std::string text = kDss;
  text.replace(text.find("void_ratio = 0.5836"), 19, "relative_density = 0.77");
  const LabCase c = parse(text);
  // e = e_max − D_r (e_max − e_min) = 0.5842; the source's 0.5836 came from dry densities.
  EXPECT_NEAR(c.test.initial_void_ratio, 0.8068 - 0.77 * (0.8068 - 0.5177), 1e-12);
  EXPECT_NEAR(c.test.initial_void_ratio, 0.5836, 1e-3);
}

TEST(LabCase, VoidRatioOutsideTheDensityBoundsWarns) {
  // Denser than e_min (D_r > 100 %): legal, but a warning in the summary and run.json.
  std::string text = kDss;
  text.replace(text.find("void_ratio = 0.5836"), 19, "void_ratio = 0.5000");
  const LabCase dense = parse(text);
  ASSERT_EQ(dense.warnings.size(), 1u);
  EXPECT_EQ(dense.warnings[0],
            "initial.void_ratio = 0.5 is below e_min = 0.5177 (relative density 106 %)");
  EXPECT_TRUE(parse(kDss).warnings.empty());
  // A model without density bounds cannot turn a relative density into a void ratio.
  std::string elastic = kElastic + kDss.substr(kDss.find("[[stage]]"));
  elastic.replace(elastic.find("void_ratio = 0.6"), 16, "relative_density = 0.5");
  EXPECT_EQ(input_failure(elastic).context().key, "initial.relative_density");
  elastic.replace(elastic.find("relative_density = 0.5"), 22,
                  "relative_density = 0.5\ne_min = 0.5\ne_max = 0.9");
  EXPECT_NEAR(parse(elastic).test.initial_void_ratio, 0.7, 1e-12);
}

TEST(LabCase, NonPositiveCsrNamesTheKey) {
  const Error e = input_failure(kDss, {"stage.0.csr=0"});
  EXPECT_EQ(e.context().key, "stage.0.csr");
  EXPECT_EQ(input_failure(kDss, {"stage.0.csr=-0.1"}).context().key, "stage.0.csr");
}

TEST(LabCase, OutputCriteriaGivenReplaceTheDefaults) {
  const OutputOptions defaults = parse(kDss).output;
  EXPECT_EQ(defaults.every, 0);
  EXPECT_DOUBLE_EQ(defaults.strain_change, 5e-6);
  EXPECT_DOUBLE_EQ(defaults.stress_change, 100.0);
  const OutputOptions every = parse(kDss + "[output]\nevery = 10\n").output;
  EXPECT_EQ(every.every, 10);
  EXPECT_EQ(every.strain_change, 0.0);
  EXPECT_EQ(every.stress_change, 0.0);
  const OutputOptions change = parse(kDss + "[output]\nstress_change_kpa = 0.5\n").output;
  EXPECT_EQ(change.every, 0);
  EXPECT_EQ(change.strain_change, 0.0);
  EXPECT_DOUBLE_EQ(change.stress_change, 500.0);
  const Error typo = input_failure(kDss + "[output]\nstrain_chnge = 1e-5\n");
  EXPECT_EQ(typo.context().key, "output.strain_chnge");
  EXPECT_NE(std::string(typo.what()).find("strain_change"), std::string::npos) << "did you mean";
  EXPECT_EQ(input_failure(kDss + "[output]\nstrain_change = -1e-5\n").context().key,
            "output.strain_change");
}

TEST(LabCase, UnknownPresetAndParameterNameTheKey) {
  const Error preset = input_failure(kDss, {"material.preset=\"ottawa\""});
  EXPECT_EQ(preset.context().key, "material.preset");
  const Error parameter = input_failure(kDss, {"material.c_ll=100"});
  EXPECT_EQ(parameter.context().key, "material.c_ll");
  EXPECT_NE(std::string(parameter.what()).find("c_l"), std::string::npos) << "did you mean";
}

TEST(LabCase, ContradictoryGeneralControlsAreRejected) {
  const Error both = input_failure(kElastic + R"(
[[stage]]
type = "general"
steps = 10
strain = { xx = 0, yy = 0, zz = 1e-5, xy = 0, yz = 0, xz = 0 }
stress_kpa = { xx = 0 }
)");
  EXPECT_EQ(both.context().key, "stage.0.stress_kpa.xx");
  const Error undrained = input_failure(kElastic + R"(
[[stage]]
type = "general"
drainage = "undrained"
steps = 10
strain = { xy = 0, yz = 0, xz = 1e-5 }
stress_kpa = { xx = 0, yy = 0, zz = 1 }
)");
  EXPECT_EQ(undrained.context().key, "stage.0.drainage");
  const Error free = input_failure(kElastic + R"(
[[stage]]
type = "general"
steps = 10
strain = { xy = 0, yz = 0, xz = 1e-5 }
)");
  EXPECT_NE(std::string(free.what()).find("xx, yy, zz"), std::string::npos) << free.what();
}

TEST(LabCase, ConflictingOrMissingStageRulesAreRejected) {
  EXPECT_EQ(input_failure(kElastic + "[[stage]]\ntype = \"simple_shear\"\ncsr = 0.1\n"
                                     "tau_amplitude_kpa = 10\n")
                .context()
                .key.substr(0, 8),
            "stage.0.");
  EXPECT_EQ(input_failure(kElastic + "[[stage]]\ntype = \"triaxial\"\n").context().key,
            "stage.0.type");
  EXPECT_EQ(input_failure(kElastic + "[[stage]]\ntype = \"triaxial\"\nq_amplitude_kpa = 10\n"
                                     "max_cycless = 3\n")
                .context()
                .key,
            "stage.0.max_cycless");
}

TEST(LabCase, RunWritesTheResultsContract) {
  const LabCase c = parse(kElastic + R"(
[[stage]]
type = "simple_shear"
csr = 0.1
strain_increment = 2e-5
max_cycles = 2
)");
  const fs::path dir = fresh_dir("contract");
  const RunOutput out = run_case(c, dir, {});
  ASSERT_TRUE(fs::exists(dir / "results.csv"));
  const std::string csv = read(dir / "results.csv");
  const std::string header = csv.substr(0, csv.find('\n'));
  for (const char* column :
       {"step", "stage", "cycle", "eps_xx", "gamma_xz", "sig_xx_kpa", "tau_xz_kpa", "p_kpa",
        "q_kpa", "eps_a", "eps_v", "eps_q", "void_ratio", "psi", "r_u", "l", "substeps"}) {
    EXPECT_NE(header.find(column), std::string::npos) << column;
  }
  const auto metrics = nlohmann::json::parse(read(dir / "metrics.json"));
  ASSERT_EQ(metrics["stages"].size(), 1u);
  const auto& stage = metrics["stages"][0];
  EXPECT_EQ(stage["half_cycles"], 4);
  EXPECT_TRUE(stage["cycles_to_initial_liquefaction"].is_null());
  EXPECT_TRUE(stage["cycles_to_amplitude"]["3pct"].is_null());
  EXPECT_EQ(stage["reversal_steps"].size(), 4u);
  // τ amplitude 10.2 kPa over G = 45 MPa: γ_SA = 0.0227 %.
  EXPECT_NEAR(out.quantities.at("stage.0.gamma_sa.3"), 10.2e3 / 45e6, 1e-12);
  EXPECT_NEAR(out.quantities.at("stage.0.max.tau_xz_kpa"), 10.2, 1e-9);
  EXPECT_EQ(out.quantities.count("stage.0.cycles_to_gamma_sa_3pct"), 0u);
  EXPECT_DOUBLE_EQ(out.quantities.at("stage.0.half_cycles"), 4.0);
  EXPECT_DOUBLE_EQ(out.quantities.at("initial.sig_zz_kpa"), 102.0);
}

TEST(LabCase, FailedRunKeepsItsPartialResults) {
  const LabCase c = parse(kElastic + R"(
[[stage]]
type = "triaxial"
q_amplitude_kpa = 900
max_strain = 0.001
strain_increment = 1e-4
)");
  const fs::path dir = fresh_dir("partial");
  EXPECT_THROW(run_case(c, dir, {}), Error);
  ASSERT_TRUE(fs::exists(dir / "results.csv")) << "finalized, not left as .partial";
  const std::string csv = read(dir / "results.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 11);  // header, initial, 10 steps
  const auto metrics = nlohmann::json::parse(read(dir / "metrics.json"));
  EXPECT_NE(metrics["error"].get<std::string>().find("q_amplitude_kpa"), std::string::npos);
}

TEST(LabCase, SweepIsIndependentOfTheThreadCount) {
  io::CaseFile file = io::CaseFile::parse(kDss + R"(
[sweep]
"material.sf" = [false, true]
"stage.0.csr" = [0.2, 0.3]
)",
                                          "sweep.toml", {"stage.0.max_cycles=2"});
  const auto axes = read_sweep(file);
  ASSERT_EQ(axes.size(), 2u);
  EXPECT_EQ(axes[0].key, "material.sf");
  EXPECT_EQ(sweep_members(axes).size(), 4u);
  EXPECT_EQ(sweep_members(axes)[1],
            (std::vector<std::string>{"material.sf=false", "stage.0.csr=0.3"}));
  const fs::path one = fresh_dir("sweep1");
  const fs::path two = fresh_dir("sweep2");
  const auto a = run_sweep(file, axes, one, {.threads = 1});
  const auto b = run_sweep(file, axes, two, {.threads = 2});
  ASSERT_EQ(a.size(), 4u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_TRUE(a[i].done) << a[i].error;
    EXPECT_EQ(a[i].quantities, b[i].quantities) << "member " << i;
    EXPECT_EQ(read(one / a[i].folder / "results.csv"), read(two / b[i].folder / "results.csv"));
  }
  EXPECT_EQ(read(one / "sweep.csv"), read(two / "sweep.csv"));
  // A larger CSR pulls the pore pressure up faster.
  EXPECT_GT(a[1].quantities.at("stage.0.max_r_u"), a[0].quantities.at("stage.0.max_r_u"));
}

}  // namespace
}  // namespace liquefy::lab

namespace liquefy::lab {
namespace {

TEST(LabCase, NonConvergenceNamesStageStepAndState) {
  const LabCase c = parse(R"(
[material]
preset = "ottawa-f65"
[initial]
p0_kpa = 100
void_ratio = 0.58
[[stage]]
type = "general"
steps = 20
stress_kpa = { xx = -10, yy = -10, zz = -10 }
strain = { xy = 0, yz = 0, xz = 0 }
)");
  // Isotropic unloading by 10 kPa per step asks for tension after step 10: no strain
  // increment gives it, and the run must stop and say where instead of drifting.
  try {
    (void)run_test(c.test, {});
    FAIL() << "accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::numerical);
    const std::string what = e.what();
    EXPECT_NE(what.find("stage.0 (general): step "), std::string::npos) << what;
    EXPECT_NE(what.find("not solved"), std::string::npos) << what;
    EXPECT_NE(what.find("state at the start of the step"), std::string::npos) << what;
  }
}

TEST(LabCase, CancelledRunFinalizesItsPartialResults) {
  const LabCase c = parse(kElastic + R"(
[[stage]]
type = "simple_shear"
csr = 0.1
max_cycles = 100
)");
  const fs::path dir = fresh_dir("cancel");
  RunHooks hooks;
  long seen = 0;
  hooks.on_step = [&](const StepRecord&) { ++seen; };
  hooks.cancelled = [&] { return seen > 100; };
  const RunOutput out = run_case(c, dir, hooks);
  EXPECT_TRUE(out.result.cancelled);
  const std::string csv = read(dir / "results.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 101);
  const auto metrics = nlohmann::json::parse(read(dir / "metrics.json"));
  EXPECT_TRUE(metrics["cancelled"].get<bool>());
  EXPECT_EQ(metrics["stages"][0]["end"], "cancelled");
}

}  // namespace
}  // namespace liquefy::lab
