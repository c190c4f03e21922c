// `liquefy calibrate` end to end: bad input names its key; known parameters are recovered from
// synthetic targets made by the model itself; bounds hold; a resumed run (after max_evaluations
// or a crash) gives the result of an uninterrupted one; the thread count changes nothing.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "calibrate/calibration.hpp"
#include "calibrate/evaluation.hpp"
#include "calibrate/spec.hpp"
#include "core/cancel.hpp"
#include "core/error.hpp"
#include "io/case_file.hpp"
#include "io/check.hpp"

namespace liquefy::calibrate {
namespace {
namespace fs = std::filesystem;

struct TempDir {
  TempDir() {
    static std::atomic<int> counter{0};
    path = fs::temp_directory_path() /
           ("liquefy-calibrate-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  fs::path path;
};

std::string read_text(const fs::path& file) {
  std::ifstream in(file);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/// A linear elastic drained triaxial to ε_a = 0.1 %: q = E ε_a and εv = (1 − 2ν) ε_a, so E
/// and ν are exactly identifiable from two quantities.
std::string elastic_case(const std::string& calibration, double q_kpa, double eps_v,
                         const std::string& young_bounds = "min = 20\nmax = 120") {
  return calibration + R"(
[[parameter]]
key = "material.young_modulus_mpa"
)" + young_bounds +
         R"(
start = 40

[[parameter]]
key = "material.poisson_ratio"
min = 0.05
max = 0.45
start = 0.35

[[target]]
name = "q at 0.1 %"
metric = "quantity"
quantity = "stage.0.final.q_kpa"
value = )" +
         std::to_string(q_kpa) + R"(
rel_tolerance = 0.01
[target.case.material]
model = "linear_elastic"
young_modulus_mpa = 50
poisson_ratio = 0.25
[target.case.initial]
p0_kpa = 100
void_ratio = 0.7
[[target.case.stage]]
type = "triaxial"
strain_increment = 2e-4
target_axial_strain = 1e-3

[[target]]
name = "volume change at 0.1 %"
metric = "quantity"
quantity = "stage.0.final.eps_v"
value = )" +
         std::to_string(eps_v) + R"(
rel_tolerance = 0.01
[target.case.material]
model = "linear_elastic"
young_modulus_mpa = 50
poisson_ratio = 0.25
[target.case.initial]
p0_kpa = 100
void_ratio = 0.7
[[target.case.stage]]
type = "triaxial"
strain_increment = 1e-4
target_axial_strain = 1e-3
)";
}

Spec spec_of(const std::string& text, const std::vector<std::string>& overrides = {}) {
  io::CaseFile file = io::CaseFile::parse(text, "calibration.toml", overrides);
  return read_spec(file);
}

CalibrationResult calibrate_into(const Spec& spec, const fs::path& dir) {
  return run_calibration(spec, {.out_dir = dir, .quiet = true});
}

const char* kSettings = R"(
[calibration]
algorithm = "bobyqa"
max_evaluations = 60
x_tolerance = 1e-7
objective_tolerance = 1e-12
threads = 1
sensitivity = false
)";

TEST(Calibrate, RecoversElasticConstantsFromTheirClosedForms) {
  // E = 60 MPa, ν = 0.3: q = 60 kPa, εv = 0.4e-3.
  const Spec spec = spec_of(elastic_case(kSettings, 60.0, 0.4e-3));
  TempDir dir;
  const CalibrationResult result = calibrate_into(spec, dir.path);
  ASSERT_FALSE(result.cancelled);
  EXPECT_NEAR(result.best.values[0], 60.0, 1e-3);
  EXPECT_NEAR(result.best.values[1], 0.3, 1e-5);
  EXPECT_LT(result.best.objective, 1e-8);
  EXPECT_GT(result.start.objective, 10.0);
  // The fragment and the preset file carry the values, ready to use.
  const std::string fragment = read_text(dir.path / "material.toml");
  EXPECT_NE(fragment.find("[material]"), std::string::npos);
  EXPECT_NE(fragment.find("model = \"linear_elastic\""), std::string::npos);
  EXPECT_NE(fragment.find("young_modulus_mpa = 6"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir.path / "calibration.preset.toml"));
  EXPECT_TRUE(fs::exists(dir.path / "calibration.json"));
  const io::CsvColumns fit = io::read_csv(dir.path / "fit.csv");
  ASSERT_EQ(fit.rows(), 2u);
  EXPECT_EQ(fit.at("within_tolerance"), (std::vector<double>{1.0, 1.0}));
}

TEST(Calibrate, RespectsTheBoundsAndSaysWhereTheOptimumSits) {
  // The target needs E = 60 MPa but E may not exceed 40: every evaluated E stays in [20, 40]
  // and the best one sits on the upper bound.
  const Spec spec = spec_of(elastic_case(kSettings, 60.0, 0.4e-3, "min = 20\nmax = 40"));
  TempDir dir;
  const CalibrationResult result = calibrate_into(spec, dir.path);
  const io::CsvColumns log = io::read_csv(dir.path / "evaluations.csv");
  ASSERT_GT(log.rows(), 3u);
  for (double e : log.at("material.young_modulus_mpa")) {
    EXPECT_GE(e, 20.0);
    EXPECT_LE(e, 40.0);
  }
  for (double nu : log.at("material.poisson_ratio")) {
    EXPECT_GE(nu, 0.05);
    EXPECT_LE(nu, 0.45);
  }
  EXPECT_NEAR(result.best.values[0], 40.0, 1e-6);
  EXPECT_NE(read_text(dir.path / "calibration.json").find("\"at_bound\": true"), std::string::npos);
}

TEST(Calibrate, ResumedRunGivesTheSameResult) {
  const std::string text = elastic_case(kSettings, 60.0, 0.4e-3);
  const Spec spec = spec_of(text);
  TempDir full, resumed, crashed;
  const CalibrationResult reference = calibrate_into(spec, full.path);
  const std::size_t rows = io::read_csv(full.path / "evaluations.csv").rows();
  ASSERT_GT(rows, 8u);

  // Stopped by max_evaluations, then continued with the full budget in the same folder.
  const Spec short_spec = spec_of(text, {"calibration.max_evaluations=6"});
  EXPECT_EQ(short_spec.fingerprint, spec.fingerprint) << "the budget does not change the result";
  calibrate_into(short_spec, resumed.path);
  EXPECT_EQ(io::read_csv(resumed.path / "evaluations.csv").rows(), 6u);
  const CalibrationResult continued = calibrate_into(spec, resumed.path);
  EXPECT_EQ(continued.cached, 6);
  EXPECT_EQ(continued.best.values, reference.best.values);
  EXPECT_EQ(continued.best.objective, reference.best.objective);
  EXPECT_EQ(continued.evaluations, reference.evaluations);
  EXPECT_EQ(io::read_csv(resumed.path / "evaluations.csv").rows(), rows);

  // A crash leaves complete rows and possibly a cut line: both are handled.
  std::istringstream lines(read_text(full.path / "evaluations.csv"));
  std::string line, kept;
  for (int n = 0; n < 2 + 5 && std::getline(lines, line); ++n) kept += line + "\n";
  std::getline(lines, line);
  kept += line.substr(0, line.size() / 2);  // the row being written when the power went
  {
    std::ofstream out(crashed.path / "evaluations.csv");
    out << kept;
  }
  const CalibrationResult after_crash = calibrate_into(spec, crashed.path);
  EXPECT_EQ(after_crash.cached, 5);
  EXPECT_EQ(after_crash.best.values, reference.best.values);
  EXPECT_EQ(after_crash.best.objective, reference.best.objective);
}

TEST(Calibrate, InterruptedRunLeavesItsEvaluationsAndResumes) {
  const Spec spec = spec_of(elastic_case(kSettings, 60.0, 0.4e-3));
  TempDir dir;
  cancel::request();
  const CalibrationResult interrupted = calibrate_into(spec, dir.path);
  cancel::reset();
  EXPECT_TRUE(interrupted.cancelled);
  EXPECT_NE(read_text(dir.path / "calibration.json").find("interrupted"), std::string::npos);
  const CalibrationResult resumed = calibrate_into(spec, dir.path);
  EXPECT_FALSE(resumed.cancelled);
  EXPECT_NEAR(resumed.best.values[0], 60.0, 1e-3);
}

TEST(Calibrate, ThreadCountDoesNotChangeTheResult) {
  const std::string text = elastic_case(kSettings, 60.0, 0.4e-3);
  TempDir one, two;
  const CalibrationResult a = calibrate_into(spec_of(text, {"calibration.threads=1"}), one.path);
  const CalibrationResult b = calibrate_into(spec_of(text, {"calibration.threads=2"}), two.path);
  EXPECT_EQ(a.best.values, b.best.values);
  EXPECT_EQ(a.best.objective, b.best.objective);
  const io::CsvColumns la = io::read_csv(one.path / "evaluations.csv");
  const io::CsvColumns lb = io::read_csv(two.path / "evaluations.csv");
  EXPECT_EQ(la.at("objective"), lb.at("objective"));
}

TEST(Calibrate, ForeignEvaluationsAreNotReused) {
  TempDir dir;
  calibrate_into(spec_of(elastic_case(kSettings, 60.0, 0.4e-3), {"calibration.max_evaluations=3"}),
                 dir.path);
  try {
    calibrate_into(spec_of(elastic_case(kSettings, 70.0, 0.4e-3)), dir.path);
    FAIL() << "another calibration's evaluations.csv was reused";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::input);
    EXPECT_NE(std::string(e.what()).find("another calibration"), std::string::npos);
  }
}

/// Synthetic targets of SANISAND-Sf on the Ottawa DSS made by the model itself at x = 5,
/// c_l = 200; the calibration starts from x = 4, c_l = 300 and must find them again. (To
/// l = 0.45 with 2e-4 strain increments: ≈ 4 cycles, 27 evaluations, 1 s of CPU.)
TEST(Calibrate, RecoversSfParametersFromTargetsTheModelMade) {
  const std::string text = R"(
[calibration]
max_evaluations = 60
x_tolerance = 1e-4
objective_tolerance = 1e-10
sensitivity = true

[[parameter]]
key = "material.x"
min = 3
max = 7
start = 4

[[parameter]]
key = "material.c_l"
min = 100
max = 400
start = 300
log = true

[[target]]
name = "cycles to l = 0.45"
metric = "cycles_to_l"
l = 0.45
value = 1
[[target]]
name = "semifluidized strain at l = 0.45"
metric = "gamma_sf_at_l"
l = 0.45
value = 1
[target.case.material]
preset = "ottawa-f65"
[target.case.initial]
sigma_v0_kpa = 102
sigma_h0_kpa = 51
void_ratio = 0.5836
[[target.case.stage]]
type = "simple_shear"
strain_increment = 2e-4
csr = 0.174
max_cycles = 60
stop = { l = 0.45 }
)";
  // Both targets use one case: the second target's [target.case] is the first's.
  std::string with_case = text;
  const std::string case_block = text.substr(text.find("[target.case.material]"));
  with_case.insert(with_case.find("[[target]]\nname = \"semifluidized"), case_block + "\n");
  Spec spec = spec_of(with_case);
  Evaluator evaluator(spec, 0);
  EXPECT_EQ(evaluator.runs_per_evaluation(), 1u) << "both targets read the same run";
  const Evaluation truth = evaluator.evaluate({{5.0, 200.0}}).front();
  ASSERT_TRUE(truth.targets[0][0].reached && truth.targets[1][0].reached);
  spec.targets[0].members[0].target = truth.targets[0][0].used;
  spec.targets[1].members[0].target = truth.targets[1][0].used;
  TempDir dir;
  const CalibrationResult result = calibrate_into(spec, dir.path);
  EXPECT_NEAR(result.best.values[0], 5.0, 0.05);
  EXPECT_NEAR(result.best.values[1], 200.0, 4.0);
  // Within 1 % of both targets (after liquefaction the metrics carry a noise of a few 0.1 %:
  // a step either ends below p_th or not).
  for (std::size_t t = 0; t < 2; ++t) {
    EXPECT_NEAR(result.best.targets[t][0].used / spec.targets[t].members[0].target, 1.0, 0.01);
  }
  ASSERT_TRUE(result.sensitivity);
  // More c_l: l grows faster, fewer cycles to l = 0.6.
  EXPECT_LT(result.sensitivity->derivatives[0][1], 0.0);
  EXPECT_TRUE(result.sensitivity->identifiable);
}

// Running a stage to the end of its stop's half-cycle (for γ_sf at l) moves where a later
// stage starts, so in a two-stage case the targets that did not ask for it get their own
// run; in a one-stage case they share it (the test above).
TEST(Calibrate, AFinishedHalfCycleIsSharedOnlyWhenNoLaterStageDependsOnIt) {
  auto spec_text = [](bool second_stage) {
    std::string case_block = R"([target.case.material]
preset = "ottawa-f65"
[target.case.initial]
sigma_v0_kpa = 102
sigma_h0_kpa = 51
void_ratio = 0.5836
[[target.case.stage]]
type = "simple_shear"
strain_increment = 2e-4
csr = 0.174
max_cycles = 60
stop = { l = 0.45 }
)";
    if (second_stage) {
      case_block += R"([[target.case.stage]]
type = "simple_shear"
strain_increment = 2e-4
csr = 0.174
max_cycles = 2
)";
    }
    return std::string(R"(
[[parameter]]
key = "material.x"
min = 3
max = 7
start = 4
[[target]]
metric = "cycles_to_l"
l = 0.45
value = 1
)") + case_block +
           R"([[target]]
metric = "gamma_sf_at_l"
l = 0.45
value = 1
)" + case_block;
  };
  EXPECT_EQ(Evaluator(spec_of(spec_text(false)), 0).runs_per_evaluation(), 1u);
  EXPECT_EQ(Evaluator(spec_of(spec_text(true)), 0).runs_per_evaluation(), 2u);
}

// --- bad input: exit 2, naming the key -----------------------------------------------------

std::string error_of(const std::string& text) {
  try {
    spec_of(text);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::input) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return {};
}

const char* kTarget = R"(
[[target]]
metric = "quantity"
quantity = "stage.0.final.q_kpa"
value = 60
[target.case.material]
model = "linear_elastic"
young_modulus_mpa = 50
poisson_ratio = 0.25
[target.case.initial]
p0_kpa = 100
void_ratio = 0.7
[[target.case.stage]]
type = "triaxial"
target_axial_strain = 1e-3
)";

// The preset file is named after the case file unless [calibration] preset says otherwise: a
// stem with spaces or '%' becomes a file name, a given name must already be one.
TEST(CalibrateInput, PresetNameDefaultsToTheCaseFileStemMadeAFileName) {
  const std::string parameter = R"(
[[parameter]]
key = "material.young_modulus_mpa"
min = 20
max = 50
)";
  io::CaseFile file = io::CaseFile::parse(parameter + kTarget, "E from q at 0.1 %.toml", {});
  EXPECT_EQ(read_spec(file).settings.preset_name, "E-from-q-at-0.1");
  const std::string e =
      error_of(std::string("[calibration]\npreset = \"my fit\"\n") + parameter + kTarget);
  EXPECT_NE(e.find("calibration.preset"), std::string::npos) << e;
}

TEST(CalibrateInput, BoundsInTheWrongOrder) {
  const std::string e = error_of(std::string(R"(
[[parameter]]
key = "material.young_modulus_mpa"
min = 50
max = 20
)") + kTarget);
  EXPECT_NE(e.find("parameter.0.max"), std::string::npos) << e;
}

TEST(CalibrateInput, AKeyTheLabCaseDoesNotAccept) {
  const std::string e = error_of(std::string(R"(
[[parameter]]
key = "material.young_modulus"
min = 20
max = 80
)") + kTarget);
  EXPECT_NE(e.find("parameter.0.key"), std::string::npos) << e;
}

TEST(CalibrateInput, AValueOutOfTheLabsRange) {
  const std::string e = error_of(std::string(R"(
[[parameter]]
key = "material.poisson_ratio"
min = 0.2
max = 0.7
start = 0.6
)") + kTarget);
  EXPECT_NE(e.find("parameter.0"), std::string::npos) << e;
}

TEST(CalibrateInput, UnknownMetricAndMissingValues) {
  std::string bad_metric = std::string(R"(
[[parameter]]
key = "material.poisson_ratio"
min = 0.1
max = 0.4
)") + kTarget;
  bad_metric.replace(bad_metric.find("metric = \"quantity\""), 19,
                     "metric = \"cycles_to_amplitdue\"");
  EXPECT_NE(error_of(bad_metric).find("target.0.metric"), std::string::npos);

  std::string sweep = std::string(R"(
[[parameter]]
key = "material.poisson_ratio"
min = 0.1
max = 0.4
)") + kTarget;
  sweep.replace(sweep.find("value = 60"), 10,
                "sweep = { \"material.young_modulus_mpa\" = [40, 50] }\nvalues = [1, 2, 3]");
  EXPECT_NE(error_of(sweep).find("target.0.values"), std::string::npos);

  std::string no_case = std::string(R"(
[[parameter]]
key = "material.poisson_ratio"
min = 0.1
max = 0.4
[[target]]
metric = "final_l"
value = 0.5
)");
  EXPECT_NE(error_of(no_case).find("target.0"), std::string::npos);
}

TEST(CalibrateInput, CurveColumnsMustBeResultsColumns) {
  TempDir dir;
  {
    std::ofstream data(dir.path / "data.csv");
    data << "eps_a,q_kpa\n0.0005,30\n0.001,60\n";
  }
  std::string text = std::string(R"(
[[parameter]]
key = "material.young_modulus_mpa"
min = 20
max = 80
)") + kTarget;
  text.replace(text.find("metric = \"quantity\""), 19,
               "metric = \"curve\"\ndata = \"" + (dir.path / "data.csv").string() +
                   "\"\nx = \"eps_a\"\ny = \"q_kpa_typo\"\ndata_y = \"q_kpa\"");
  EXPECT_NE(error_of(text).find("target.0.y"), std::string::npos);
}

}  // namespace
}  // namespace liquefy::calibrate
