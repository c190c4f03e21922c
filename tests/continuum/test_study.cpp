// Studies: the [[variant]]s of one case run side by side into their own folders, each as the
// case run alone, and are compared in summary.csv / summary.json.
#include <gtest/gtest.h>
#include <omp.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "continuum/study.hpp"
#include "core/error.hpp"

using namespace liquefy;
namespace fs = std::filesystem;

namespace {
// An elastic shear column (walls on vertical rollers) shaken at its base.
const char* kStudy = R"(
gravity = 9.81
[mesh]
x_max = 0.5
zones_wide = 1
[[mesh.layer]]
name = "soil"
top_z = [4.0]
zones_high = 8
[[material]]
name = "soil"
model = "linear_elastic"
bulk_modulus_mpa = 40.0
shear_modulus_mpa = 20.0
density = 2000
void_ratio = 0.6
[[motion]]
name = "shake"
kind = "ramped_sine"
amplitude_g = 0.1
frequency_hz = 5.0
cycles = 3
ramp_cycles = 1
[[recorder]]
name = "top"
x = 0.0
depth = 0.0
[[recorder]]
name = "mid"
x = 0.0
depth = 2.0
[[recorder]]
name = "middle_zone"
at = "zone"
x = 0.25
depth = 2.25
[[variant]]
name = "soft"
[[variant]]
name = "stiff"
label = "stiffer soil"
set = ["material.0.shear_modulus_mpa=40.0"]
[summary]
displacement = ["top"]
pore_pressure = []
acceleration = ["top", "mid"]
[[stage]]
name = "gravity"
mode = "static"
[[stage.fix]]
group = "base"
axis = "both"
[[stage.fix]]
group = "left"
axis = "z"
[[stage.fix]]
group = "right"
axis = "z"
[[stage]]
name = "shaking"
mode = "dynamic"
duration_s = 0.7
rayleigh_xi = 0.02
rayleigh_f_hz = 5.0
record_interval_s = 0.002
[[stage.free]]
group = "base"
axis = "x"
[[stage.velocity]]
group = "base"
axis = "x"
motion = "shake"
[[stage]]
name = "after"
mode = "dynamic"
duration_s = 0.1
)";

fs::path fresh_dir(const std::string& name) {
  auto dir = fs::temp_directory_path() / ("liquefy_study_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string slurp(const fs::path& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

continuum::SlopeRunResult run(const std::string& text, const fs::path& dir,
                              const std::vector<std::string>& overrides = {}) {
  io::CaseFile file = io::CaseFile::parse(text, (dir / "study.toml").string(), overrides);
  io::TableReader root = file.root();
  return continuum::run_continuum_case(file, root, dir, true);
}
}  // namespace

TEST(Study, RetriedMaterialUpdatesWarnOncePerRun) {
  // One model: its total; a study: each variant's total, never the per-stage shares nor the
  // summary's copies; no retries, no warning.
  EXPECT_TRUE(liquefy::continuum::material_retry_warnings({{"material_retries", 0.0}}).empty());
  const auto single = liquefy::continuum::material_retry_warnings(
      {{"material_retries", 47.0}, {"stage.6.material_retries", 47.0}});
  ASSERT_EQ(single.size(), 1u);
  EXPECT_EQ(single[0].rfind("the run: 47 material updates failed", 0), 0u) << single[0];
  const auto study =
      liquefy::continuum::material_retry_warnings({{"reference.material_retries", 0.0},
                                                   {"sf.material_retries", 3.0},
                                                   {"sf.stage.6.material_retries", 3.0},
                                                   {"summary.sf.material_retries", 3.0},
                                                   {"summary.ratio.sf.material_retries", 1.0},
                                                   {"sf.drift_material_retries_x", 5.0}});
  ASSERT_EQ(study.size(), 1u);
  EXPECT_EQ(study[0].rfind("sf: 3 material updates failed", 0), 0u) << study[0];
}

TEST(Study, VariantsRunIntoTheirFoldersAndAreCompared) {
  const auto dir = fresh_dir("two");
  const auto result = run(kStudy, dir);
  EXPECT_EQ(result.result_type, "continuum_study");
  for (const char* v : {"soft", "stiff"}) {
    EXPECT_TRUE(fs::exists(dir / v / "history.csv")) << v;
    EXPECT_TRUE(fs::exists(dir / v / "spectra.csv")) << v;
    EXPECT_TRUE(fs::exists(dir / v / "run.json")) << v;
  }
  const auto& q = result.quantities;
  // Each variant's own quantities, prefixed; the statistics are the shaking stage's.
  EXPECT_EQ(q.at("soft.statistics_stage"), 1.0);
  EXPECT_EQ(q.at("soft.top.ax_g.max"), q.at("soft.stage.1.top.ax_g.max"));
  const double soft = q.at("summary.soft.top.sa_1hz_g");
  const double stiff = q.at("summary.stiff.top.sa_1hz_g");
  EXPECT_GT(soft, 0.0);
  EXPECT_DOUBLE_EQ(q.at("summary.ratio.stiff.top.sa_1hz_g"), stiff / soft);
  // A location is not compared.
  EXPECT_FALSE(q.contains("summary.ratio.stiff.max_displacement_at_x_m"));
  const std::string csv = slurp(dir / "summary.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "quantity,soft,stiff,ratio_stiff_to_soft");
  EXPECT_NE(csv.find("\ntop.ux_rel_m,"), std::string::npos);
  EXPECT_NE(csv.find("\nmid.sa_1hz_g,"), std::string::npos);
  EXPECT_NE(slurp(dir / "summary.json").find("\"label\": \"stiffer soil\""), std::string::npos);
}

// A variant is the case run alone with its overrides, whatever runs beside it and whatever
// the thread count: its folder holds the same bytes.
TEST(Study, AVariantIsTheCaseRunAloneWithItsOverrides) {
  const auto study = fresh_dir("alone_study");
  const int available = omp_get_max_threads();
  omp_set_num_threads(2);
  run(kStudy, study);
  omp_set_num_threads(available);
  std::string alone = kStudy;
  const auto cut = alone.find("[[variant]]");
  alone.erase(cut, alone.find("[summary]") - cut);
  const auto single = fresh_dir("alone_single");
  const auto result = run(alone, single, {"material.0.shear_modulus_mpa=40.0"});
  EXPECT_EQ(result.result_type, "continuum");
  for (const char* file : {"history.csv", "spectra.csv", "statistics.json"})
    EXPECT_EQ(slurp(single / file), slurp(study / "stiff" / file)) << file;
  // A single model writes the same summary, one column.
  EXPECT_EQ(slurp(single / "summary.csv").substr(0, 15), "quantity,model\n");
}

// restart.study resumes each variant from <study>/<variant>/checkpoint.ckpt: from the last
// periodic checkpoint of a finished study, every variant's outputs are the same bytes.
TEST(Study, RestartStudyContinuesEachVariantFromItsCheckpoint) {
  const auto first = fresh_dir("restart_first");
  const auto original = run(kStudy, first, {"checkpoint.interval_s=0.3"});
  for (const char* v : {"soft", "stiff"})
    ASSERT_TRUE(fs::exists(first / v / "checkpoint.ckpt")) << v;
  const auto resumed_dir = fresh_dir("restart_resumed");
  const auto resumed =
      run(kStudy, resumed_dir,
          {"checkpoint.interval_s=0.3", "restart.study=\"" + first.string() + "\""});
  for (const char* v : {"soft", "stiff"})
    for (const char* file : {"history.csv", "spectra.csv", "statistics.json"})
      EXPECT_EQ(slurp(resumed_dir / v / file), slurp(first / v / file)) << v << "/" << file;
  EXPECT_EQ(slurp(resumed_dir / "summary.csv"), slurp(first / "summary.csv"));
  // Both keys on a study's base are an input error naming restart.checkpoint.
  try {
    run(kStudy, fresh_dir("restart_both"),
        {"restart.study=\"" + first.string() + "\"", "restart.checkpoint=\"x.ckpt\""});
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::input) << e.what();
    EXPECT_EQ(e.context().key, "restart.checkpoint") << e.what();
  }
}

TEST(Study, BadVariantsAreInputErrorsNamingTheKey) {
  const auto dir = fresh_dir("bad");
  const auto key_of = [&](const std::vector<std::string>& overrides) {
    try {
      run(kStudy, dir, overrides);
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::input) << e.what();
      return e.context().key;
    }
    ADD_FAILURE() << "no error";
    return std::string();
  };
  EXPECT_EQ(key_of({"variant.1.name=\"soft\""}), "variant.1.name");
  EXPECT_EQ(key_of({"variant.0.name=\"Has Space\""}), "variant.0.name");
  // A variant's own override is checked like the case's.
  EXPECT_EQ(key_of({"variant.1.set=[\"material.0.shear_modulus_mpa=-1\"]"}),
            "material.0.shear_modulus_mpa");
  EXPECT_EQ(key_of({"summary.acceleration=[\"nowhere\"]"}), "summary.acceleration");
}
