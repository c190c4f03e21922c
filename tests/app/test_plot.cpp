// `liquefy plot` end to end: a run of the test command, its figures declared in
// tests/app/fixtures/figures/test_series.py (found through LIQUEFY_FIGURES_PATH), rendered by
// the real executable with Debian's python3.
#include <gtest/gtest.h>

#include <sstream>

#include "support.hpp"

namespace liquefy::app::testing {
namespace {
namespace fs = std::filesystem;

class Plot : public ::testing::Test {
 protected:
  void SetUp() override {
    if (run_process({"/usr/bin/python3", "-c", "import matplotlib, numpy"}).exit_code != 0) {
      GTEST_SKIP() << "/usr/bin/python3 has no matplotlib/numpy (run scripts/setup)";
    }
  }
  fs::path make_run(const fs::path& out, double p0_kpa) {
    write_text(dir / "c.toml",
               "[series]\ne0 = 0.7\nrows = 20\np0_kpa = " + std::to_string(p0_kpa) + "\n");
    std::ostringstream sink;
    const auto outcome = run_case(
        *find_case_command("series"),
        CaseRunRequest{.case_file = dir / "c.toml", .out_dir = out, .quiet = true}, sink, sink);
    EXPECT_EQ(outcome.exit_code, kExitOk) << sink.str();
    return out;
  }
  ProcessResult plot(std::vector<std::string> args) {
    args.insert(args.begin(), {liquefy_executable().string(), "plot"});
    return run_process(
        args, {"LIQUEFY_FIGURES_PATH=" + (source_dir() / "tests/app/fixtures/figures").string(),
               "LIQUEFY_PYTHON_DIR=" + (source_dir() / "python").string()});
  }
  static void expect_png(const fs::path& file) {
    ASSERT_TRUE(fs::is_regular_file(file)) << file;
    EXPECT_GT(fs::file_size(file), 5000u) << file;  // axes, ticks and a line: never a blank stub
    EXPECT_EQ(read_text(file).substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  }
  TempDir dir;
};

TEST_F(Plot, ResultsFolderRendersItsDeclaredFigures) {
  const fs::path run = make_run(dir / "run", 100.0);
  const ProcessResult r = plot({run.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_png(run / "figures" / "pressure_history.png");
  expect_png(run / "figures" / "void_ratio.png");
  EXPECT_NE(r.out.find((run / "figures" / "pressure_history.png").string()), std::string::npos)
      << r.out;
  // No temporary left behind.
  for (const auto& entry : fs::directory_iterator(run / "figures")) {
    EXPECT_EQ(entry.path().extension(), ".png") << entry.path();
  }
}

TEST_F(Plot, OutOptionChoosesTheFiguresFolder) {
  const fs::path run = make_run(dir / "run", 100.0);
  const ProcessResult r = plot({run.string(), "--out", (dir / "figs").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_png(dir / "figs" / "pressure_history.png");
  EXPECT_FALSE(fs::exists(run / "figures"));
}

TEST_F(Plot, SweepOverlaysMembersAndPlotsItsSummary) {
  fs::create_directories(dir / "sweep");
  make_run(dir / "sweep" / "p0-100", 100.0);
  make_run(dir / "sweep" / "p0-200", 200.0);
  write_text(dir / "sweep" / "run.json", R"({"result_type": "test_series_sweep", "status": "ok"})");
  write_text(dir / "sweep" / "summary.csv", "p0_kpa,final_p_kpa\n100,110\n200,220\n");
  const ProcessResult r = plot({(dir / "sweep").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_png(dir / "sweep" / "figures" / "final_pressure.png");
  expect_png(dir / "sweep" / "figures" / "pressure_history.png");
  // The overlay of two members is a different picture from one member alone.
  plot({(dir / "sweep" / "p0-100").string()});
  EXPECT_NE(read_text(dir / "sweep" / "figures" / "pressure_history.png"),
            read_text(dir / "sweep" / "p0-100" / "figures" / "pressure_history.png"));
}

TEST_F(Plot, UnknownResultTypeOrMissingRunJsonExitTwo) {
  write_text(dir / "run.json", R"({"result_type": "no_such_type"})");
  const ProcessResult unknown = plot({dir.path.string()});
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.err.find("no_such_type"), std::string::npos) << unknown.err;
  EXPECT_NE(unknown.err.find("test_series"), std::string::npos) << unknown.err;  // the known list

  fs::create_directories(dir / "empty");
  const ProcessResult missing = plot({(dir / "empty").string()});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("no run.json"), std::string::npos) << missing.err;

  const ProcessResult absent = plot({(dir / "absent").string()});
  EXPECT_EQ(absent.exit_code, 2);
}

TEST_F(Plot, BrokenResultsFileFailsThatFigureWithItsName) {
  const fs::path run = make_run(dir / "run", 100.0);
  write_text(run / "series.csv", "time_s,p_kpa,e\n0,1\n");
  const ProcessResult r = plot({run.string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("figure pressure_history"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("row 2"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace liquefy::app::testing
