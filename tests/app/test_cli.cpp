// The command line: case subcommand options through CLI11, `verify`, `plot` and the real
// executable's --version / usage errors.
#include <gtest/gtest.h>

#include <sstream>

#include "support.hpp"

namespace liquefy::app::testing {
namespace {
namespace fs = std::filesystem;

int parse_and_run(std::vector<std::string> args) {
  CLI::App app{"test"};
  app.add_flag("--quiet,-q");
  int exit_code = -1;
  add_case_subcommand(app, *find_case_command("series"), exit_code);
  std::reverse(args.begin(), args.end());  // CLI11 takes a reversed vector
  app.parse(args);
  return exit_code;
}

TEST(CaseSubcommand, OptionsReachTheRunner) {
  TempDir dir;
  write_text(dir / "c.toml", "[series]\ne0 = 0.7\n");
  const int code =
      parse_and_run({"series", "--set", "series.rows=3", (dir / "c.toml").string(), "--set",
                     "series.p0_kpa=150", "--out", (dir / "o").string(), "--quiet"});
  EXPECT_EQ(code, kExitOk);
  const nlohmann::json run = read_json(dir / "o" / "run.json");
  EXPECT_EQ(run["overrides"], nlohmann::json::array({"series.rows=3", "series.p0_kpa=150"}));
  EXPECT_EQ(read_csv(dir / "o" / "series.csv").size(), 4u);
}

TEST(CaseSubcommand, GlobalQuietIsSeenBySubcommands) {
  for (const bool given : {false, true}) {
    CLI::App app{"test"};
    app.add_flag("--quiet,-q");
    CLI::App* sub = app.add_subcommand("x");
    bool seen = !given;
    sub->callback([&] { seen = quiet_requested(*sub); });
    app.parse(given ? std::vector<std::string>{"x", "--quiet"} : std::vector<std::string>{"x"});
    EXPECT_EQ(seen, given);
  }
}

class Verify : public ::testing::Test {
 protected:
  void SetUp() override { fs::create_directories(dir / "series"); }
  VerifyResult verify(std::vector<fs::path> cases, bool reduced = false, bool quiet = false) {
    std::ostringstream out_stream;
    std::ostringstream err_stream;
    VerifyResult r = verify_cases(VerifyRequest{.cases = std::move(cases),
                                                .out_root = dir / "runs",
                                                .reduced = reduced,
                                                .quiet = quiet},
                                  out_stream, err_stream);
    out = out_stream.str();
    err = err_stream.str();
    return r;
  }
  std::string last_line() const {
    std::istringstream lines(out);
    std::string line, last;
    while (std::getline(lines, line)) last = line;
    return last;
  }
  TempDir dir;
  std::string out, err;
};

TEST_F(Verify, OneLinePerCaseAndTheTotals) {
  write_text(
      dir / "series" / "good.toml",
      "[series]\ne0 = 0.7\n[[check]]\nname = \"p\"\nquantity = \"final.p_kpa\"\nmin = 100\n");
  write_text(
      dir / "series" / "bad.toml",
      "[series]\ne0 = 0.7\n[[check]]\nname = \"p high\"\nquantity = \"final.p_kpa\"\nmin = 500\n");
  const VerifyResult r = verify(expand_case_paths(dir / "series"));
  EXPECT_EQ(r.passed, 1);
  EXPECT_EQ(r.failed, 1);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(last_line(), "1 passed, 1 failed");
  EXPECT_TRUE(contains_regex(
      out, R"(FAIL  [^ ]*bad\.toml  \[series\]  [0-9.]+ s  checks 0 passed, 1 failed  \(exit 3)"))
      << out;
  EXPECT_TRUE(contains_regex(
      out, R"(PASS  [^ ]*good\.toml  \[series\]  [0-9.]+ s  checks 1 passed, 0 failed)"))
      << out;
  EXPECT_NE(err.find("check failed: p high"), std::string::npos) << err;
  EXPECT_EQ(read_json(dir / "runs" / "series-good" / "run.json")["status"], "ok");
  EXPECT_TRUE(fs::exists(dir / "runs" / "series-bad" / "checks.json"));
}

TEST_F(Verify, AllPassingExitsZeroAndQuietPrintsOnlyTheTotals) {
  write_text(dir / "series" / "a.toml", "[series]\ne0 = 0.7\n");
  fs::create_directories(dir / "elsewhere");
  write_text(dir / "elsewhere" / "b.toml", "command = \"series\"\n[series]\ne0 = 0.6\n");
  const VerifyResult r =
      verify({dir / "series" / "a.toml", dir / "elsewhere" / "b.toml"}, false, true);
  EXPECT_EQ(r.exit_code, kExitOk);
  EXPECT_EQ(out, "2 passed, 0 failed\n");
}

TEST_F(Verify, ReducedAppliesTheCaseOverrides) {
  write_text(dir / "series" / "long.toml",
             "[series]\ne0 = 0.7\nrows = 50\n[reduced]\nset = [\"series.rows=2\"]\n");
  ASSERT_EQ(verify({dir / "series" / "long.toml"}, /*reduced=*/true).exit_code, kExitOk) << err;
  EXPECT_EQ(read_csv(dir / "runs" / "series-long" / "series.csv").size(), 3u);
}

TEST_F(Verify, UnrunnableCasesFailWithTheirMessage) {
  fs::create_directories(dir / "nowhere");
  write_text(dir / "nowhere" / "x.toml", "[series]\ne0 = 0.7\n");
  write_text(dir / "series" / "broken.toml", "[series]\ne0 = = 1\n");
  write_text(dir / "series" / "negative.toml", "[series]\ne0 = -1\n");
  const VerifyResult r = verify({dir / "nowhere" / "x.toml", dir / "series" / "broken.toml",
                                 dir / "series" / "negative.toml"});
  EXPECT_EQ(r.failed, 3);
  EXPECT_EQ(last_line(), "0 passed, 3 failed");
  EXPECT_NE(err.find("'nowhere'"), std::string::npos) << err;
  EXPECT_NE(err.find("broken.toml:2:"), std::string::npos) << err;
  EXPECT_NE(err.find("series.e0"), std::string::npos) << err;
}

TEST(Executable, VersionNamesVersionAndGitHash) {
  const ProcessResult r = run_process({liquefy_executable().string(), "--version"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_TRUE(contains_regex(r.out, R"(^liquefy [0-9]+\.[0-9]+\.[0-9]+ \(git [0-9a-z]+\))"))
      << r.out;
}

TEST(Executable, UsageErrorsExitTwo) {
  EXPECT_EQ(run_process({liquefy_executable().string(), "--no-such-option"}).exit_code, 2);
  EXPECT_EQ(run_process({liquefy_executable().string(), "plot"}).exit_code, 2);
  const ProcessResult help = run_process({liquefy_executable().string(), "--help"});
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("plot"), std::string::npos);
  EXPECT_NE(help.out.find("verify"), std::string::npos);
}

TEST(Executable, VerifyMissingPathIsInputError) {
  const ProcessResult r =
      run_process({liquefy_executable().string(), "verify", "/no/such/case.toml"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("/no/such/case.toml"), std::string::npos) << r.err;
}

// docs/results.md's column lists are `liquefy columns --markdown`, and every column the lab
// writes is in them.
TEST(ResultsDocs, CommittedColumnsMatchTheCode) {
  const ProcessResult r = run_process({liquefy_executable().string(), "columns", "--markdown"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string doc = read_text(source_dir() / "docs" / "results.md");
  EXPECT_NE(doc.find(r.out), std::string::npos)
      << "docs/results.md is stale: regenerate its section \"Columns\" with `liquefy columns "
         "--markdown`";
  TempDir dir;
  write_text(dir / "c.toml",
             "command = \"lab\"\n[material]\nmodel = \"linear_elastic\"\nbulk_modulus_mpa = "
             "100\nshear_modulus_mpa = 50\n[initial]\np0_kpa = 100\nvoid_ratio = 0.7\n"
             "[[stage]]\ntype = \"triaxial\"\ntarget_axial_strain = 1e-4\nstrain_increment = "
             "1e-5\n[sweep]\n\"initial.p0_kpa\" = [50, 100]\n");
  const ProcessResult run =
      run_process({liquefy_executable().string(), "lab", (dir / "c.toml").string(), "--out",
                   (dir / "o").string(), "--quiet"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  for (const auto& csv : {dir / "o" / "member-00" / "results.csv", dir / "o" / "sweep.csv"}) {
    const auto rows = read_csv(csv);
    ASSERT_FALSE(rows.empty()) << csv;
    for (std::string column : rows.front()) {
      if (column == "initial.p0_kpa") column = "<key>";
      if (column.rfind("stage.0.", 0) == 0) column = "stage.<k>." + column.substr(8);
      EXPECT_NE(r.out.find("| `" + column + "` |"), std::string::npos) << csv << ": " << column;
    }
  }
}

// OpenMP threads wait passively unless the user chose otherwise (libgomp reads the policy
// when it loads: `liquefy` sets it and runs itself again).
TEST(ThreadPolicy, OpenMpWaitsPassivelyUnlessTheUserChoseOtherwise) {
  TempDir dir;
  write_text(dir / "c.toml",
             "command = \"lab\"\n[material]\nmodel = \"linear_elastic\"\nbulk_modulus_mpa = "
             "100\nshear_modulus_mpa = 50\n[initial]\np0_kpa = 100\nvoid_ratio = 0.7\n"
             "[[stage]]\ntype = \"triaxial\"\ntarget_axial_strain = 1e-4\nstrain_increment = "
             "1e-5\n");
  const auto policy = [&](const std::vector<std::string>& env, const std::string& out) {
    std::vector<std::string> argv{"/usr/bin/env", "-u", "OMP_WAIT_POLICY", "-u", "GOMP_SPINCOUNT"};
    argv.insert(argv.end(), env.begin(), env.end());
    for (const std::string& arg :
         {liquefy_executable().string(), std::string("lab"), (dir / "c.toml").string(),
          std::string("--out"), (dir / out).string(), std::string("--quiet")}) {
      argv.push_back(arg);
    }
    const ProcessResult run = run_process(argv);
    EXPECT_EQ(run.exit_code, 0) << run.err;
    return read_json(dir / out / "run.json")["environment"]["OMP_WAIT_POLICY"];
  };
  EXPECT_EQ(policy({}, "default"), "passive");
  EXPECT_EQ(policy({"OMP_WAIT_POLICY=active"}, "active"), "active");
  EXPECT_TRUE(policy({"GOMP_SPINCOUNT=1000"}, "spincount").is_null());
}

}  // namespace
}  // namespace liquefy::app::testing
