// The run lifecycle through a test-only command: run.json, exit codes for every kind of bad
// input, output folder checks, --set and [reduced] overrides, handler failures.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "core/cancel.hpp"
#include "core/error.hpp"
#include "support.hpp"

namespace liquefy::app::testing {
namespace {
namespace fs = std::filesystem;

/// A valid series case followed by `extra` (checks, [reduced], ...).
std::string fmt_case(const std::string& extra) {
  return "[series]\ne0 = 0.7\n" + extra;
}

struct RunResult {
  CaseRunOutcome outcome;
  std::string out;
  std::string err;
};

class Runner : public ::testing::Test {
 protected:
  /// One fresh run of `case_text` into out_dir (an earlier run's folder is removed first:
  /// the runner refuses to mix runs).
  RunResult run(const std::string& case_text, std::vector<std::string> overrides = {},
                bool reduced = false) {
    write_text(case_file, case_text);
    fs::remove_all(out_dir);
    return run_file(case_file, out_dir, std::move(overrides), reduced);
  }
  RunResult run_file(const fs::path& file, const fs::path& out,
                     std::vector<std::string> overrides = {}, bool reduced = false,
                     const CaseCommand& command = series_command()) {
    std::ostringstream out_stream;
    std::ostringstream err_stream;
    CaseRunRequest request{.case_file = file,
                           .overrides = std::move(overrides),
                           .out_dir = out,
                           .quiet = false,
                           .reduced = reduced};
    RunResult r;
    r.outcome = run_case(command, request, out_stream, err_stream);
    r.out = out_stream.str();
    r.err = err_stream.str();
    return r;
  }
  /// Bad input: exit 2, exactly one "error:" line naming what is wrong, no results.
  void expect_input_error(const RunResult& r, const std::vector<std::string>& fragments) {
    EXPECT_EQ(r.outcome.exit_code, kExitInputError) << r.err;
    EXPECT_EQ(r.outcome.status, io::RunStatus::failed);
    EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    for (const std::string& f : fragments)
      EXPECT_NE(r.err.find(f), std::string::npos) << f << " in: " << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    // Bad input leaves no results folder, wherever it was found.
    EXPECT_FALSE(fs::exists(out_dir)) << out_dir;
    EXPECT_TRUE(r.outcome.out_dir.empty());
  }

  TempDir dir;
  fs::path case_file = dir / "sample.toml";
  fs::path out_dir = dir / "out";
};

TEST_F(Runner, RunJsonRecordsResolvedCaseWithDefaultsAndOverrides) {
  const auto before = std::chrono::steady_clock::now();
  const RunResult r = run("[series]\ne0 = 0.7\np0_kpa = 100.0\n", {"series.p0_kpa=200"});
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - before).count();
  ASSERT_EQ(r.outcome.exit_code, kExitOk) << r.err;
  EXPECT_EQ(r.outcome.status, io::RunStatus::ok);
  EXPECT_TRUE(r.err.empty()) << r.err;

  const nlohmann::json run = read_json(out_dir / "run.json");
  EXPECT_EQ(run["status"], "ok");
  EXPECT_EQ(run["command"], "series");
  EXPECT_EQ(run["result_type"], kSeriesResultType);
  EXPECT_EQ(run["case_name"], "sample");
  EXPECT_EQ(run["error"], "");
  EXPECT_DOUBLE_EQ(run["case"]["series"]["e0"].get<double>(), 0.7);
  EXPECT_DOUBLE_EQ(run["case"]["series"]["p0_kpa"].get<double>(), 200.0);  // the override
  EXPECT_EQ(run["case"]["series"]["rows"].get<long long>(), 5);            // a default
  EXPECT_EQ(run["overrides"], nlohmann::json::array({"series.p0_kpa=200"}));
  EXPECT_EQ(run["summary"]["rows"], 5);
  const double wall = run["wall_time_s"].get<double>();
  EXPECT_GE(wall, 0.0);
  EXPECT_LE(wall, elapsed + 1e-3);
  EXPECT_NEAR(r.outcome.wall_seconds, wall, 1e-3);
  EXPECT_FALSE(run["end_time"].is_null());

  // The copy of the case carries the override and parses back to the same value.
  const std::string copy = read_text(out_dir / "case.toml");
  EXPECT_NE(copy.find("p0_kpa = 200"), std::string::npos) << copy;
  const auto rows = read_csv(out_dir / "series.csv");
  ASSERT_EQ(rows.size(), 6u);
  EXPECT_DOUBLE_EQ(std::stod(rows[1][1]), 200.0);  // p = p0 at t = 0
  EXPECT_NE(r.out.find("series: ok"), std::string::npos) << r.out;
}

TEST_F(Runner, MissingCaseFileIsInputErrorAndCreatesNothing) {
  const RunResult r = run_file(dir / "nope.toml", out_dir);
  expect_input_error(r, {"nope.toml", "does not exist"});
  EXPECT_FALSE(fs::exists(out_dir));
}

TEST_F(Runner, MalformedTomlNamesFileAndLine) {
  const RunResult r = run("[series]\ne0 = 0.7\np0_kpa = = 3\n");
  expect_input_error(r, {"sample.toml:3:"});
  EXPECT_FALSE(fs::exists(out_dir));
}

TEST_F(Runner, UnknownKeySuggestsTheKnownOne) {
  const RunResult r = run("[series]\ne0 = 0.7\nrowz = 3\n");
  expect_input_error(r, {"series.rowz", "did you mean 'rows'"});
}

TEST_F(Runner, WrongTypeNamesKeyAndValue) {
  const RunResult r = run("[series]\ne0 = \"dense\"\n");
  expect_input_error(r, {"series.e0", "dense"});
}

TEST_F(Runner, NegativeVoidRatioNamesKeyValueAndAllowedRange) {
  const RunResult r = run("[series]\ne0 = -0.5\n");
  expect_input_error(r, {"sample.toml:2:", "series.e0", "-0.5", "> 0"});
  EXPECT_FALSE(fs::exists(out_dir / "series.csv.partial"));
}

TEST_F(Runner, MissingRequiredKeyIsInputError) {
  const RunResult r = run("[series]\nrows = 3\n");
  expect_input_error(r, {"series.e0"});
}

TEST_F(Runner, OutputFolderUnderARegularFileIsInputError) {
  write_text(dir / "plain-file", "not a folder\n");
  write_text(case_file, "[series]\ne0 = 0.7\n");
  const RunResult r = run_file(case_file, dir / "plain-file" / "run1");
  EXPECT_EQ(r.outcome.exit_code, kExitInputError);
  EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("is a file"), std::string::npos) << r.err;
  EXPECT_EQ(read_text(dir / "plain-file"), "not a folder\n");
}

TEST_F(Runner, OutputFolderThatIsAFileIsInputError) {
  write_text(dir / "plain-file", "x");
  write_text(case_file, "[series]\ne0 = 0.7\n");
  const RunResult r = run_file(case_file, dir / "plain-file");
  EXPECT_EQ(r.outcome.exit_code, kExitInputError);
  EXPECT_NE(r.err.find("not a folder"), std::string::npos) << r.err;
}

TEST_F(Runner, RejectedCaseRemovesTheFoldersItCreated) {
  const fs::path nested = dir / "a" / "b" / "c";
  write_text(case_file, "[series]\ne0 = 0.7\np0_kpa = = 3\n");
  const RunResult r = run_file(case_file, nested);
  EXPECT_EQ(r.outcome.exit_code, kExitInputError);
  EXPECT_FALSE(fs::exists(dir / "a"));
}

TEST_F(Runner, SetOverrideWithUnknownKeyOrBadValueIsInputError) {
  const RunResult unknown = run("[series]\ne0 = 0.7\n", {"series.p0_kap=50"});
  expect_input_error(unknown, {"p0_kap", "did you mean 'p0_kpa'"});
  fs::remove_all(out_dir);
  const RunResult negative = run("[series]\ne0 = 0.7\n", {"series.p0_kpa=-5"});
  expect_input_error(negative, {"--set series.p0_kpa=-5", "> 0"});
}

TEST_F(Runner, ReducedOverridesApplyOnlyOnRequestAndSetWins) {
  const std::string text =
      "[series]\ne0 = 0.7\nrows = 8\n[reduced]\nset = [\"series.rows=2\", "
      "\"series.p0_kpa=50\"]\n";
  ASSERT_EQ(run(text).outcome.exit_code, kExitOk);
  EXPECT_EQ(read_csv(out_dir / "series.csv").size(), 9u);

  const RunResult reduced = run(text, {"series.p0_kpa=70"}, /*reduced=*/true);
  ASSERT_EQ(reduced.outcome.exit_code, kExitOk) << reduced.err;
  const auto rows = read_csv(out_dir / "series.csv");
  EXPECT_EQ(rows.size(), 3u);
  EXPECT_DOUBLE_EQ(std::stod(rows[1][1]), 70.0);  // --set comes after [reduced]
  const nlohmann::json run_json = read_json(out_dir / "run.json");
  EXPECT_EQ(run_json["overrides"],
            nlohmann::json::array({"series.rows=2", "series.p0_kpa=50", "series.p0_kpa=70"}));
}

TEST_F(Runner, ReducedEntriesMustBeKeyValueStrings) {
  const RunResult r = run("[series]\ne0 = 0.7\n[reduced]\nset = [\"series.rows\"]\n", {}, true);
  expect_input_error(r, {"reduced.set", "key=value"});
}

TEST_F(Runner, CommandKeyMustMatchTheCommand) {
  const RunResult ok = run("command = \"series\"\n[series]\ne0 = 0.7\n");
  EXPECT_EQ(ok.outcome.exit_code, kExitOk) << ok.err;
  fs::remove_all(out_dir);
  const RunResult wrong = run("command = \"lab\"\n[series]\ne0 = 0.7\n");
  expect_input_error(wrong, {"liquefy lab", "liquefy series"});
}

/// The series command whose handler runs `body`; without read_case (the handler reads the
/// case) unless `reads_case_first`.
CaseCommand throwing_command(std::function<void()> body, bool reads_case_first = false) {
  CaseCommand c = series_command();
  if (!reads_case_first) c.read_case = nullptr;
  c.run = [body](RunContext& context) {
    context.case_file.root().accept_all();
    body();
  };
  return c;
}

TEST_F(Runner, HandlerExceptionsAreReportedNeverEscape) {
  write_text(case_file, "[series]\ne0 = 0.7\n");
  struct Case {
    std::function<void()> body;
    int exit_code;
    std::string message;
  };
  const std::vector<Case> cases{
      {[] { throw Error(ErrorKind::numerical, "integration diverged"); }, 1,
       "integration diverged"},
      {[] { throw std::runtime_error("plain failure"); }, 1, "internal error: plain failure"},
      {[] { throw std::bad_alloc(); }, 1, "out of memory"},
      {[] { throw 42; }, 1, "internal error"},
      {[] { throw input_error("bad initial state"); }, 2, "bad initial state"},
  };
  for (const Case& c : cases) {
    fs::remove_all(out_dir);
    const RunResult r = run_file(case_file, out_dir, {}, false, throwing_command(c.body));
    EXPECT_EQ(r.outcome.exit_code, c.exit_code) << c.message;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    if (c.exit_code == kExitInputError) {
      // Found by the handler or not, bad input leaves no folder behind.
      EXPECT_FALSE(fs::exists(out_dir));
      continue;
    }
    const nlohmann::json run = read_json(out_dir / "run.json");
    EXPECT_EQ(run["status"], "failed");
    EXPECT_NE(run["error"].get<std::string>().find(c.message), std::string::npos);
  }
}

TEST_F(Runner, CancellationDuringTheHandlerIsInterrupted) {
  write_text(case_file, "[series]\ne0 = 0.7\nrows = 3\n");
  CaseCommand c = series_command();
  const auto inner = c.run;
  c.run = [inner](RunContext& context) {
    cancel::request();
    inner(context);
  };
  const RunResult r = run_file(case_file, out_dir, {}, false, c);
  cancel::reset();
  EXPECT_EQ(r.outcome.exit_code, kExitInterrupted);
  EXPECT_EQ(read_json(out_dir / "run.json")["status"], "interrupted");
  EXPECT_EQ(read_csv(out_dir / "series.csv").size(), 1u);  // header only, finalized
}

TEST_F(Runner, QuietPrintsNothingOnSuccess) {
  write_text(case_file, "[series]\ne0 = 0.7\n");
  std::ostringstream out;
  std::ostringstream err;
  const auto outcome =
      run_case(series_command(),
               CaseRunRequest{.case_file = case_file, .out_dir = out_dir, .quiet = true}, out, err);
  EXPECT_EQ(outcome.exit_code, kExitOk);
  EXPECT_TRUE(out.str().empty()) << out.str();
  EXPECT_TRUE(err.str().empty()) << err.str();
}

TEST_F(Runner, ReusedOutputFolderIsRefusedUnlessForcedAndForceEmptiesIt) {
  ASSERT_EQ(run("[series]\ne0 = 0.7\n").outcome.exit_code, kExitOk);
  fs::create_directories(out_dir / "member-00");
  write_text(out_dir / "member-00" / "stale.csv", "old\n");
  write_text(out_dir / "sweep.csv", "old\n");
  write_text(case_file, "[series]\ne0 = 0.6\n");
  const RunResult refused = run_file(case_file, out_dir);
  EXPECT_EQ(refused.outcome.exit_code, kExitInputError);
  EXPECT_NE(refused.err.find("holds another run's results"), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find("--force"), std::string::npos) << refused.err;
  // Refusing touched nothing: the earlier run is intact.
  EXPECT_EQ(read_json(out_dir / "run.json")["case"]["series"]["e0"], 0.7);
  EXPECT_TRUE(fs::exists(out_dir / "sweep.csv"));

  std::ostringstream out, err;
  const auto forced = run_case(
      series_command(),
      CaseRunRequest{.case_file = case_file, .out_dir = out_dir, .quiet = true, .force = true}, out,
      err);
  ASSERT_EQ(forced.exit_code, kExitOk) << err.str();
  EXPECT_EQ(read_json(out_dir / "run.json")["case"]["series"]["e0"], 0.6);
  EXPECT_FALSE(fs::exists(out_dir / "sweep.csv"));
  EXPECT_FALSE(fs::exists(out_dir / "member-00"));
  EXPECT_TRUE(fs::exists(out_dir / "series.csv"));
}

// A command that resumes in place (calibrate) keeps the folder of its own earlier run without
// --force; another command's folder is still refused, and --force still starts over.
TEST_F(Runner, AResumingCommandKeepsItsOwnEarlierRunOnly) {
  CaseCommand resuming = series_command();
  resuming.resumes_in_out_dir = true;
  write_text(case_file, "[series]\ne0 = 0.7\n");
  std::ostringstream out, err;
  const auto request = CaseRunRequest{.case_file = case_file, .out_dir = out_dir, .quiet = true};
  ASSERT_EQ(run_case(resuming, request, out, err).exit_code, kExitOk) << err.str();
  write_text(out_dir / "progress.csv", "kept\n");
  ASSERT_EQ(run_case(resuming, request, out, err).exit_code, kExitOk) << err.str();
  EXPECT_EQ(read_text(out_dir / "progress.csv"), "kept\n");

  resuming.name = "other";
  EXPECT_EQ(run_case(resuming, request, out, err).exit_code, kExitInputError);
  EXPECT_TRUE(fs::exists(out_dir / "progress.csv"));
  resuming.name = "series";
  auto forced = request;
  forced.force = true;
  ASSERT_EQ(run_case(resuming, forced, out, err).exit_code, kExitOk) << err.str();
  EXPECT_FALSE(fs::exists(out_dir / "progress.csv"));
}

TEST_F(Runner, ForceNeverEmptiesAFolderThatIsNotARun) {
  fs::create_directories(out_dir);
  write_text(out_dir / "thesis.tex", "precious\n");
  write_text(case_file, "[series]\ne0 = 0.7\n");
  std::ostringstream out, err;
  const auto r =
      run_case(series_command(),
               CaseRunRequest{.case_file = case_file, .out_dir = out_dir, .force = true}, out, err);
  EXPECT_EQ(r.exit_code, kExitInputError);
  EXPECT_NE(err.str().find("holds no run.json"), std::string::npos) << err.str();
  EXPECT_EQ(read_text(out_dir / "thesis.tex"), "precious\n");
  // An empty existing folder is fine without --force.
  fs::remove_all(out_dir);
  fs::create_directories(out_dir);
  EXPECT_EQ(run_file(case_file, out_dir).outcome.exit_code, kExitOk);
}

// Two runs started at once into a fresh `runs/`: the one rejected for bad input removes
// its own folder and no more, even though it created the parent the other run now uses.
TEST_F(Runner, RejectedRunRemovesOnlyItsOwnFolderNotASiblingInTheParentItCreated) {
  const fs::path shared_parent = dir / "runs";
  const fs::path sibling = shared_parent / "other-run";
  write_text(case_file, "[series]\ne0 = 0.7\n");
  const RunResult r =
      run_file(case_file, shared_parent / "this-run", {}, false, throwing_command([&] {
                 fs::create_directories(sibling);
                 write_text(sibling / "results.csv", "other run\n");
                 throw input_error("bad initial state");
               }));
  EXPECT_EQ(r.outcome.exit_code, kExitInputError);
  EXPECT_FALSE(fs::exists(shared_parent / "this-run"));
  EXPECT_EQ(read_text(sibling / "results.csv"), "other run\n");
  // Alone, the created parents go too.
  fs::remove_all(shared_parent);
  const RunResult alone = run_file(case_file, shared_parent / "this-run", {}, false,
                                   throwing_command([] { throw input_error("bad"); }));
  EXPECT_EQ(alone.outcome.exit_code, kExitInputError);
  EXPECT_FALSE(fs::exists(shared_parent));
}

// A command that reads its case as it goes (continuum) and meets bad input in a later
// stage keeps what the earlier stages wrote, marked failed, with exit 2.
TEST_F(Runner, LateInputErrorKeepsWhatTheCommandAlreadyWrote) {
  write_text(case_file, "[series]\ne0 = 0.7\n");
  const RunResult r = run_file(case_file, out_dir, {}, false, throwing_command([&] {
                                 write_text(out_dir / "checkpoint.ckpt", "stage 1\n");
                                 throw input_error("stage 2: V_p must exceed V_s");
                               }));
  EXPECT_EQ(r.outcome.exit_code, kExitInputError);
  EXPECT_EQ(read_text(out_dir / "checkpoint.ckpt"), "stage 1\n");
  EXPECT_EQ(read_json(out_dir / "run.json")["status"], "failed");
}

// A resuming command that refuses the folder (another case's evaluations) leaves the
// earlier run's run.json and case.toml exactly as they were.
TEST_F(Runner, ARefusedResumeLeavesTheEarlierRunsRecord) {
  CaseCommand resuming = series_command();
  resuming.resumes_in_out_dir = true;
  write_text(case_file, "[series]\ne0 = 0.7\n");
  std::ostringstream out, err;
  const auto request = CaseRunRequest{.case_file = case_file, .out_dir = out_dir, .quiet = true};
  ASSERT_EQ(run_case(resuming, request, out, err).exit_code, kExitOk) << err.str();
  const std::string manifest = read_text(out_dir / "run.json");
  const std::string case_text = read_text(out_dir / "case.toml");

  write_text(case_file, "[series]\ne0 = 0.6\n");
  resuming.run = [](RunContext& context) {
    context.case_file.root().accept_all();
    throw input_error("evaluations.csv belongs to another calibration");
  };
  EXPECT_EQ(run_case(resuming, request, out, err).exit_code, kExitInputError);
  EXPECT_EQ(read_text(out_dir / "run.json"), manifest);
  EXPECT_EQ(read_text(out_dir / "case.toml"), case_text);
}

TEST_F(Runner, ForceNeverEmptiesAFolderWhoseRunJsonIsNotALiquefyManifest) {
  fs::create_directories(out_dir);
  write_text(out_dir / "run.json", "{\"experiment\": 3}\n");
  write_text(out_dir / "notes.txt", "mine\n");
  write_text(case_file, "[series]\ne0 = 0.7\n");
  std::ostringstream out, err;
  const auto r =
      run_case(series_command(),
               CaseRunRequest{.case_file = case_file, .out_dir = out_dir, .force = true}, out, err);
  EXPECT_EQ(r.exit_code, kExitInputError);
  EXPECT_EQ(read_text(out_dir / "notes.txt"), "mine\n");
}

TEST_F(Runner, InputErrorInAnExistingEmptyFolderLeavesItEmpty) {
  fs::create_directories(out_dir);
  write_text(case_file, "[series]\ne0 = 0.7\n");
  const RunResult r = run_file(case_file, out_dir, {}, false,
                               throwing_command([] { throw input_error("bad initial state"); }));
  EXPECT_EQ(r.outcome.exit_code, kExitInputError);
  ASSERT_TRUE(fs::is_directory(out_dir));
  EXPECT_TRUE(fs::is_empty(out_dir));
}

// Once the case has been read in full (read_case), an input error is one the computation
// met, e.g. a CSR the material cannot reach: the partial results stay, marked failed.
TEST_F(Runner, InputErrorMetByTheComputationKeepsTheFolder) {
  write_text(case_file, "[series]\ne0 = 0.7\n");
  const RunResult r = run_file(case_file, out_dir, {}, false,
                               throwing_command([] { throw input_error("did not reach the csr"); },
                                                /*reads_case_first=*/true));
  EXPECT_EQ(r.outcome.exit_code, kExitInputError);
  EXPECT_EQ(r.outcome.out_dir, out_dir);
  EXPECT_EQ(read_json(out_dir / "run.json")["status"], "failed");
  EXPECT_NE(read_json(out_dir / "run.json")["error"].get<std::string>().find("did not reach"),
            std::string::npos);
}

TEST_F(Runner, TypoIsReportedInsteadOfTheErrorItCaused) {
  write_text(case_file, "[series]\ne0 = 0.7\ncsrr = 0.1\n");
  CaseCommand c = series_command();
  c.read_case = nullptr;
  c.run = [](RunContext& context) {
    auto series = context.case_file.root().table("series");
    (void)series.real("e0", io::Range::positive());
    if (!series.has("csr")) throw series.error("e0", "needs an ending or a reversal rule");
  };
  const RunResult r = run_file(case_file, out_dir, {}, false, c);
  expect_input_error(r, {"sample.toml:3:1", "series.csrr", "did you mean 'csr'"});
  EXPECT_EQ(r.err.find("ending"), std::string::npos) << r.err;
}

TEST_F(Runner, SuspiciousValuesWarnOnStderrInTheSummaryAndRunJson) {
  const RunResult r = run("[series]\ne0 = 0.7\np0_kpa = 5000\n");
  ASSERT_EQ(r.outcome.exit_code, kExitOk) << r.err;
  EXPECT_NE(r.err.find("warning: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("series.p0_kpa' = 5000: outside the usual range [1, 1000]"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.out.find("1 warning (run.json)"), std::string::npos) << r.out;
  const nlohmann::json run_json = read_json(out_dir / "run.json");
  ASSERT_EQ(run_json["warnings"].size(), 1u);
  EXPECT_NE(run_json["warnings"][0].get<std::string>().find("not a soil stress"),
            std::string::npos);
  EXPECT_TRUE(read_json(out_dir / "run.json")["warnings"].is_array());
  EXPECT_EQ(run("[series]\ne0 = 0.7\n").out.find("warning"), std::string::npos);
}

TEST(RunnerPaths, DefaultOutputFolderIsRunsCaseTimestamp) {
  const auto when = std::chrono::sys_days{std::chrono::year{2026} / 3 / 4} + std::chrono::hours{5} +
                    std::chrono::minutes{6} + std::chrono::seconds{7};
  EXPECT_EQ(timestamp_for_path(when), "20260304-050607");
  const fs::path p = default_out_dir("triaxial", std::chrono::system_clock::now());
  EXPECT_TRUE(contains_regex(p.string(), "^runs/triaxial-[0-9]{8}-[0-9]{6}(-[0-9]+)?$")) << p;
}

TEST(Registry, CommandsAreSortedAndFoundByName) {
  register_case_command(
      CaseCommand{.name = "zz-test", .description = "", .result_type = "", .run = {}});
  register_case_command(
      CaseCommand{.name = "aa-test", .description = "", .result_type = "", .run = {}});
  const auto& commands = case_commands();
  EXPECT_TRUE(
      std::is_sorted(commands.begin(), commands.end(),
                     [](const CaseCommand& a, const CaseCommand& b) { return a.name < b.name; }));
  ASSERT_NE(find_case_command("zz-test"), nullptr);
  EXPECT_EQ(find_case_command("zz-test")->name, "zz-test");
  EXPECT_EQ(find_case_command("missing"), nullptr);
}

TEST(Registry, CaseFileCommandFromFolderOrCommandKey) {
  TempDir dir;
  fs::create_directories(dir / "series");
  fs::create_directories(dir / "other");
  write_text(dir / "series" / "a.toml", "[series]\ne0 = 0.7\n");
  write_text(dir / "other" / "b.toml", "command = \"series\"\n");
  write_text(dir / "other" / "c.toml", "x = 1\n");
  write_text(dir / "other" / "d.toml", "command = \"serie\"\n");
  EXPECT_EQ(command_for_case_file(dir / "series" / "a.toml").name, "series");
  EXPECT_EQ(command_for_case_file(dir / "other" / "b.toml").name, "series");
  try {
    (void)command_for_case_file(dir / "other" / "c.toml");
    ADD_FAILURE() << "folder 'other' names no command";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::input);
    EXPECT_NE(std::string(e.what()).find("'other'"), std::string::npos) << e.what();
  }
  try {
    (void)command_for_case_file(dir / "other" / "d.toml");
    ADD_FAILURE() << "'serie' is no command";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean 'series'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace liquefy::app::testing

namespace liquefy::app::testing {
namespace {

class Checks : public Runner {};

TEST_F(Checks, PassingChecksWriteChecksJsonAndExitZero) {
  // p(t) = p0 (1 + 0.1 sin t): the last of 5 rows is at t = 0.4.
  const double final_p = 100.0 * (1.0 + 0.1 * std::sin(0.4));
  const RunResult r = run(fmt_case(
      "[[check]]\nname = \"final p in range\"\nquantity = \"final.p_kpa\"\nmin = 103\nmax = 104.5\n"
      "[[check]]\nname = \"final p exact\"\nquantity = \"final.p_kpa\"\nvalue = " +
      std::to_string(final_p) + "\nrel_tol = 1e-6\n"));
  ASSERT_EQ(r.outcome.exit_code, kExitOk) << r.err;
  EXPECT_EQ(r.outcome.checks_passed, 2);
  const nlohmann::json checks = read_json(out_dir / "checks.json");
  EXPECT_EQ(checks["passed"], 2);
  EXPECT_EQ(checks["failed"], 0);
  ASSERT_EQ(checks["checks"].size(), 2u);
  EXPECT_EQ(checks["checks"][0]["name"], "final p in range");
  EXPECT_NEAR(checks["checks"][0]["measured"].get<double>(), final_p, 1e-6);
  const nlohmann::json run_json = read_json(out_dir / "run.json");
  EXPECT_EQ(run_json["status"], "ok");
  EXPECT_EQ(run_json["summary"]["checks"]["passed"], 2);
  EXPECT_EQ(run_json["summary"]["rows"], 5);  // the handler's own summary is kept
  EXPECT_NE(r.out.find("checks: 2 passed, 0 failed"), std::string::npos) << r.out;
}

TEST_F(Checks, FailedOrUnreachedCheckExitsThree) {
  const RunResult r = run(fmt_case(
      "[[check]]\nname = \"too high\"\nquantity = \"final.p_kpa\"\nmin = 200\n"
      "[[check]]\nname = \"never reached\"\nquantity = \"stage.0.gamma_sa.3\"\nmin = 1\n"));
  EXPECT_EQ(r.outcome.exit_code, kExitChecksFailed) << r.err;
  EXPECT_EQ(r.outcome.checks_failed, 2);
  EXPECT_NE(r.err.find("check failed: too high"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("check failed: never reached"), std::string::npos) << r.err;
  const nlohmann::json checks = read_json(out_dir / "checks.json");
  EXPECT_EQ(checks["failed"], 2);
  EXPECT_FALSE(checks["checks"][1]["passed"].get<bool>());
  const nlohmann::json run_json = read_json(out_dir / "run.json");
  EXPECT_EQ(run_json["summary"]["checks"]["failed"], 2);
  EXPECT_EQ(run_json["error"], "2 of 2 checks failed");
}

TEST_F(Checks, CurveCheckAgainstReferenceColumns) {
  std::string good = "time_s,p_kpa\n";
  std::string shifted = "time_s,p_kpa\n";
  for (int i = 0; i < 5; ++i) {
    const double t = 0.1 * i;
    good += std::to_string(t) + "," + std::to_string(100.0 * (1.0 + 0.1 * std::sin(t))) + "\n";
    shifted += std::to_string(t) + "," + std::to_string(130.0) + "\n";
  }
  write_text(dir / "good.csv", good);
  write_text(dir / "shifted.csv", shifted);
  auto curve = [](const std::string& reference) {
    return "[[check]]\nname = \"curve\"\nkind = \"curve\"\nresults = \"series.csv\"\nx = "
           "\"time_s\"\n"
           "y = \"p_kpa\"\nreference = \"" +
           reference + "\"\nrel_tol = 0.01\n";
  };
  EXPECT_EQ(run(fmt_case(curve("good.csv"))).outcome.exit_code, kExitOk);
  EXPECT_EQ(run(fmt_case(curve("shifted.csv"))).outcome.exit_code, kExitChecksFailed);
}

TEST_F(Checks, MalformedCheckIsInputErrorBeforeAnyComputation) {
  const RunResult r =
      run(fmt_case("[[check]]\nname = \"x\"\nquantity = \"final.p_kpa\"\nmin = 1\nmaxx = 3\n"));
  expect_input_error(r, {"check.0.maxx", "did you mean"});
  EXPECT_FALSE(fs::exists(out_dir));
}

TEST_F(Checks, CheckOnAQuantityThatDoesNotExistIsAnInputErrorListingTheAvailableOnes) {
  const RunResult r =
      run(fmt_case("[[check]]\nname = \"typo\"\nquantity = \"final.p_kap\"\nmin = 1\n"));
  expect_input_error(r, {"sample.toml:5:", "check.0.quantity", "\"final.p_kap\"",
                         "did you mean 'final.p_kpa'", "final.e"});
  // Pattern names: any index matches <n>, anything else does not.
  EXPECT_EQ(run(fmt_case("[[check]]\nname = \"n\"\nquantity = \"stage.0.gamma_sa.12\"\nmin = 1\n"))
                .outcome.exit_code,
            kExitChecksFailed);  // known but never reached
  EXPECT_EQ(run(fmt_case("[[check]]\nname = \"n\"\nquantity = \"stage.0.gamma_sa.x\"\nmin = 1\n"))
                .outcome.exit_code,
            kExitInputError);
}

TEST_F(Checks, FullOnlyChecksAreSkippedInReducedRuns) {
  const std::string text = fmt_case(
      "[reduced]\nset = [\"series.rows=2\"]\n"
      "[[check]]\nname = \"full\"\nquantity = \"final.p_kpa\"\nmin = 1000\nfull_only = true\n");
  const RunResult reduced = run(text, {}, /*reduced=*/true);
  EXPECT_EQ(reduced.outcome.exit_code, kExitOk) << reduced.err;
  EXPECT_EQ(reduced.outcome.checks_skipped, 1);
  EXPECT_EQ(run(text).outcome.exit_code, kExitChecksFailed);
}

}  // namespace
}  // namespace liquefy::app::testing
