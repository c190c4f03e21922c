// The case-file driver: bad input names its key, Ctrl-C leaves finalized outputs.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include <fmt/format.h>

#include "continuum/motion.hpp"
#include "continuum/recorders.hpp"
#include "continuum/slope_case.hpp"
#include "core/cancel.hpp"
#include "core/error.hpp"

using namespace liquefy;

namespace {
const char* kColumn = R"(
gravity = 0.0
[mesh]
x_max = 0.25
zones_wide = 1
[[mesh.layer]]
name = "soil"
top_z = [5.0]
zones_high = 20
[[material]]
name = "soil"
model = "linear_elastic"
bulk_modulus_mpa = 40.0
shear_modulus_mpa = 20.0
density = 2000
void_ratio = 0.6
[[motion]]
name = "pulse"
kind = "velocity_pulse"
amplitude_m_s = 0.1
duration_s = 0.05
[[recorder]]
name = "top"
z = 5.0
x = 0.0
[[stage]]
mode = "dynamic"
duration_s = 0.1
[[stage.fix]]
group = "base"
axis = "z"
[[stage.fix]]
group = "left"
axis = "z"
[[stage.fix]]
group = "right"
axis = "z"
[[stage.velocity]]
group = "base"
axis = "x"
motion = "pulse"
)";

std::filesystem::path fresh_dir(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() / ("liquefy_continuum_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

ErrorContext run_expecting_input_error(const std::vector<std::string>& overrides) {
  io::CaseFile file = io::CaseFile::parse(kColumn, "column.toml", overrides);
  io::TableReader root = file.root();
  try {
    continuum::run_slope_case(root, fresh_dir("bad"), true);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::input) << e.what();
    return e.context();
  }
  ADD_FAILURE() << "no error";
  return {};
}
}  // namespace

TEST(SlopeCase, RunsAndPublishesQuantities) {
  io::CaseFile file = io::CaseFile::parse(kColumn, "column.toml", {});
  io::TableReader root = file.root();
  const auto dir = fresh_dir("ok");
  const auto result = continuum::run_slope_case(root, dir, true);
  EXPECT_FALSE(result.interrupted);
  EXPECT_TRUE(std::filesystem::exists(dir / "history.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir / "spectra.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir / "grid.pvd"));
  // Free-surface doubling of the 0.1 m/s pulse after 5 m at Vs = 100 m/s.
  EXPECT_NEAR(result.quantities.at("top.vx_m_per_s.absmax"), 0.2, 0.01);
  EXPECT_NEAR(result.quantities.at("top.vx_m_per_s.time_of_absmax"), 0.075, 0.003);
}

TEST(SlopeCase, BadInputNamesTheKey) {
  EXPECT_EQ(run_expecting_input_error({"material.0.density=-5"}).key, "material.0.density");
  EXPECT_EQ(run_expecting_input_error({"stage.0.mode=\"quasi\""}).key, "stage.0.mode");
  EXPECT_EQ(run_expecting_input_error({"mesh.layer.0.zones_high=0"}).key,
            "mesh.layer.0.zones_high");
  // Fixed and prescribed on the same component.
  EXPECT_EQ(run_expecting_input_error({"stage.0.fix.0.axis=\"both\""}).key, "boundary.velocity");
  // A time step above the stable limit.
  EXPECT_EQ(run_expecting_input_error({"stage.0.timestep_s=0.1"}).key, "dynamic.timestep");
}

TEST(SlopeCase, InterruptLeavesFinalizedOutputs) {
  io::CaseFile file = io::CaseFile::parse(kColumn, "column.toml", {});
  io::TableReader root = file.root();
  const auto dir = fresh_dir("interrupt");
  cancel::request();
  const auto result = continuum::run_slope_case(root, dir, true);
  cancel::reset();
  EXPECT_TRUE(result.interrupted);
  EXPECT_TRUE(std::filesystem::exists(dir / "history.csv"));
  EXPECT_FALSE(std::filesystem::exists(dir / "history.csv.partial"));
}

// A recorded accelerogram given as a CSV file (kind = "csv") drives the model exactly as the
// same motion synthesized: the CSV of the synthesized ramped sine gives the same history.
TEST(SlopeCase, CsvMotionEqualsTheSameMotionSynthesized) {
  const auto dir = fresh_dir("csv_motion");
  const continuum::TimeSeries sine = continuum::ramped_sine(
      {.amplitude = 0.2, .frequency = 5.0, .cycles = 2, .ramp_cycles = 0.5, .dt = 0.001});
  {
    std::ofstream out(dir / "sine.csv");
    out << "time_s,acc_g\n";
    for (std::size_t i = 0; i < sine.time.size(); ++i)
      out << fmt::format("{:.17g},{:.17g}\n", sine.time[i], sine.value[i]);
  }
  const auto history = [&](const std::vector<std::string>& motion) {
    std::vector<std::string> overrides = {"stage.0.velocity.0.motion=\"shake\""};
    overrides.insert(overrides.end(), motion.begin(), motion.end());
    std::string text = kColumn;
    text += "[[motion]]\nname = \"shake\"\n";
    io::CaseFile file = io::CaseFile::parse(text, (dir / "column.toml").string(), overrides);
    io::TableReader root = file.root();
    const auto out = dir / (motion.size() > 2 ? "csv" : "synthesized");
    std::filesystem::create_directories(out);
    continuum::run_slope_case(root, out, true);
    std::ifstream in(out / "history.csv");
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  };
  const std::string synthesized =
      history({"motion.1.kind=\"ramped_sine\"", "motion.1.amplitude_g=0.2",
               "motion.1.frequency_hz=5.0", "motion.1.cycles=2", "motion.1.ramp_cycles=0.5"});
  const std::string recorded =
      history({"motion.1.kind=\"csv\"", "motion.1.file=\"sine.csv\"", "motion.1.units=\"g\""});
  EXPECT_GT(synthesized.size(), 1000u);
  EXPECT_EQ(recorded, synthesized);
}

// The column list users read (`liquefy columns`, docs/results.md) is the list history.csv
// writes: one name per column, each explained, no legacy names of the old outputs.
TEST(SlopeCase, RecorderColumnsAreDocumentedOnceEach) {
  using continuum::RecorderKind;
  for (RecorderKind kind : {RecorderKind::node, RecorderKind::zone, RecorderKind::group}) {
    const auto& docs = continuum::recorder_column_docs(kind);
    const auto& names = continuum::recorder_columns(kind);
    ASSERT_EQ(docs.size(), names.size());
    for (std::size_t i = 0; i < docs.size(); ++i) {
      EXPECT_EQ(docs[i].name, names[i]);
      EXPECT_FALSE(docs[i].description.empty()) << docs[i].name;
      EXPECT_NE(docs[i].name, "ru");
      EXPECT_NE(docs[i].name, "e");
      for (std::size_t j = 0; j < i; ++j) EXPECT_NE(docs[i].name, docs[j].name);
    }
  }
}
