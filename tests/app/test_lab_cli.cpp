// `liquefy lab` as a user meets it (the real executable): a sweep over a key the case does
// not read, typos hidden behind other messages, out-of-range and non-finite values, a missing
// stage type, suspicious states, checks on quantities that do not exist, sweep members'
// run.json, and Ctrl-C through `timeout -s INT` on single runs, sweeps and DEM runs.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <fstream>

#include "dem/checkpoint.hpp"
#include "dem/simulation.hpp"
#include "support.hpp"

namespace liquefy::app::testing {
namespace {
namespace fs = std::filesystem;

constexpr const char* kShort = "max_cycles = 3\nstrain_increment = 4e-5\n";
constexpr const char* kLong = "max_cycles = 200\nstrain_increment = 1e-6\n";

/// A small undrained DSS: `stage` is the [[stage]] table after its type (kShort is added
/// unless it sets max_cycles itself), `tail` follows.
std::string dss_case(const std::string& stage = "csr = 0.2\n", const std::string& tail = "",
                     const std::string& initial = "void_ratio = 0.6\n") {
  const std::string size = stage.find("max_cycles") == std::string::npos ? kShort : "";
  return "title = \"DSS\"\n[material]\npreset = \"ottawa-f65\"\n[initial]\nsigma_v0_kpa = 100\n"
         "sigma_h0_kpa = 50\n" +
         initial + "[[stage]]\ntype = \"simple_shear\"\n" + stage + size + tail;
}

class LabCli : public ::testing::Test {
 protected:
  ProcessResult lab(const std::string& text, std::vector<std::string> args = {},
                    const std::vector<std::string>& env = {}) {
    write_text(case_file, text);
    fs::remove_all(out);
    std::vector<std::string> argv{liquefy_executable().string(), "lab", case_file.string(), "--out",
                                  out.string()};
    argv.insert(argv.end(), args.begin(), args.end());
    return run_process(argv, env);
  }
  /// Exit 2, one error line holding every fragment, no results folder.
  void expect_input_error(const ProcessResult& r, const std::vector<std::string>& fragments) {
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    for (const auto& f : fragments)
      EXPECT_NE(r.err.find(f), std::string::npos) << f << " in " << r.err;
    EXPECT_FALSE(fs::exists(out)) << "an input error left " << out;
  }

  TempDir dir;
  fs::path case_file = dir / "dss.toml";
  fs::path out = dir / "out";
};

TEST_F(LabCli, SweepOverAKeyNothingReadsIsAnInputError) {
  // The docs' own old syntax: "csr" is no key of the case, "stage.0.csr" is.
  expect_input_error(
      lab(dss_case("csr = 0.2\n"), {"--set", "sweep.csr=[0.1,0.15]"}),
      {"sweep key 'csr' is not a key this case reads", "did you mean 'stage.0.csr'"});
  expect_input_error(lab(dss_case("csr = 0.2\n", "[sweep]\nfoo = [0.1, 0.15]\n")),
                     {"dss.toml:", "sweep key 'foo'"});
  // A key the case reads with a default (material.sf) is a fine sweep key.
  const ProcessResult ok =
      lab(dss_case("csr = 0.2\n", "[sweep]\n\"material.sf\" = [false, true]\n"), {"--quiet"});
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
}

TEST_F(LabCli, TyposAreNamedFirst) {
  expect_input_error(lab(dss_case("csrr = 0.2\n")),
                     {"dss.toml:10:1", "stage.0.csrr", "did you mean 'csr'"});
  expect_input_error(lab(dss_case("csr = 0.2\n", "", "void_ration = 0.6\n")),
                     {"initial.void_ration", "did you mean 'void_ratio'"});
  std::string misspelt_table = dss_case("csr = 0.2\n");
  misspelt_table.replace(misspelt_table.find("[initial]"), 9, "[intial]");
  expect_input_error(lab(misspelt_table), {"unknown table [intial]; did you mean [initial]?"});
  expect_input_error(lab(dss_case("csr = 0.2\n"), {"--set", "stage.0.stop.gamma_sa=0.03", "--set",
                                                   "stage.0.stop.gama_sa=0.03"}),
                     {"stage.0.stop.gama_sa", "did you mean 'gamma_sa'"});
}

TEST_F(LabCli, StageWithoutTypeIsAnInputErrorNotAnInternalOne) {
  std::string text = dss_case("csr = 0.2\n");
  text.erase(text.find("type = \"simple_shear\"\n"), 22);
  expect_input_error(lab(text), {"stage.0.type", "missing required key", "\"simple_shear\""});
}

TEST_F(LabCli, RangesAndFinitenessAreCheckedAtReadTime) {
  expect_input_error(lab(dss_case("csr = 1.4\n")),
                     {"stage.0.csr", "1.4", "value out of range", "(0, 1]"});
  expect_input_error(lab(dss_case("csr = inf\n")), {"stage.0.csr", "not a finite number"});
  expect_input_error(lab(dss_case("csr = nan\n")), {"stage.0.csr", "not a finite number"});
  expect_input_error(lab(dss_case("csr = 0.2\n"), {"--set", "initial.sigma_v0_kpa=-inf"}),
                     {"--set initial.sigma_v0_kpa=-inf", "not a finite number"});
  expect_input_error(lab(dss_case("csr = 0.2\nmax_cycles = 3\nstrain_increment = 0.5\n")),
                     {"stage.0.strain_increment", "(0, 0.01]"});
}

TEST_F(LabCli, SuspiciousButLegalStatesWarnInTheSummaryAndRunJson) {
  // e = 0.45 < e_min = 0.5177 of Ottawa F-65: D_r > 100 %.
  const ProcessResult r = lab(dss_case("csr = 0.2\n", "", "void_ratio = 0.45\n"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("initial.void_ratio = 0.45 is below e_min"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("relative density 123 %"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("1 warning (run.json)"), std::string::npos) << r.out;
  const auto run = read_json(out / "run.json");
  ASSERT_EQ(run["warnings"].size(), 1u) << run.dump(2);
  EXPECT_NE(run["warnings"][0].get<std::string>().find("e_min = 0.5177"), std::string::npos);
}

TEST_F(LabCli, CheckOnAQuantityThatDoesNotExistListsTheAvailableOnes) {
  const std::string check =
      "[[check]]\nname = \"liquefies\"\nquantity = \"stage.0.cycles_to_liquifaction\"\nmin = 1\n";
  expect_input_error(lab(dss_case("csr = 0.2\n", check)),
                     {"check.0.quantity", "no such quantity",
                      "did you mean 'stage.0.cycles_to_liquefaction'", "stage.0.max_r_u"});
  // Known but not reached (a dense sample at a small CSR) is a failed check, not bad input.
  const std::string unreached =
      "[[check]]\nname = \"3 %\"\nquantity = \"stage.0.cycles_to_gamma_sa_3pct\"\nmin = 1\n";
  EXPECT_EQ(lab(dss_case("csr = 0.05\nmax_cycles = 1\n", unreached)).exit_code, 3);
}

/// The last line of a process's stdout.
std::string last_line(const std::string& text) {
  const std::string trimmed = text.substr(0, text.find_last_not_of('\n') + 1);
  return trimmed.substr(trimmed.find_last_of('\n') + 1);
}

TEST_F(LabCli, FinalLineGivesTheHeadlineMetricsAndProgressEndsAtFullPercent) {
  // Loose enough to liquefy within kShort's 3 cycles (e = 0.8 no longer reaches CSR 0.2 in its
  // first half-cycle with the preset's low-stress cut-off).
  const ProcessResult cyclic = lab(dss_case("csr = 0.2\n", "", "void_ratio = 0.7\n"));
  ASSERT_EQ(cyclic.exit_code, 0) << cyclic.err;
  const std::string line = last_line(cyclic.out);
  EXPECT_EQ(line.rfind("lab: ok in ", 0), 0u) << line;
  const auto stage = read_json(out / "metrics.json")["stages"][0];
  const std::string liquefaction =
      stage["cycles_to_initial_liquefaction"].is_null()
          ? fmt::format("no initial liquefaction in N = {:g}", stage["cycles"].get<double>())
          : fmt::format("initial liquefaction at N = {:g}",
                        stage["cycles_to_initial_liquefaction"].get<double>());
  EXPECT_NE(line.find("results in " + out.string() + " — " + liquefaction), std::string::npos)
      << line;
  EXPECT_NE(line.find(fmt::format("final r_u = {:.3g}", stage["final_r_u"].get<double>())),
            std::string::npos)
      << line;
  // The progress line's end (stdout is no terminal: one plain line) reads 100 %.
  EXPECT_NE(cyclic.out.find("100.0% (100/100 %)"), std::string::npos) << cyclic.out;
  EXPECT_NE(cyclic.out.find("[done]"), std::string::npos) << cyclic.out;

  const ProcessResult drained =
      lab("[material]\npreset = \"ottawa-f65\"\n[initial]\np0_kpa = 100\nvoid_ratio = 0.6\n"
          "[[stage]]\ntype = \"triaxial\"\ndrainage = \"drained\"\nstrain_increment = 1e-4\n"
          "target_axial_strain = 0.01\n");
  ASSERT_EQ(drained.exit_code, 0) << drained.err;
  EXPECT_TRUE(contains_regex(last_line(drained.out),
                             " — final q = [0-9.]+ kPa, ε_a = 1 %, ε_v = -?[0-9.e-]+ %$"))
      << drained.out;

  const ProcessResult sweep =
      lab(dss_case("csr = 0.2\n", "[sweep]\n\"stage.0.csr\" = [0.15, 0.25]\n"));
  ASSERT_EQ(sweep.exit_code, 0) << sweep.err;
  EXPECT_NE(last_line(sweep.out).find(" — 2 of 2 members ok"), std::string::npos) << sweep.out;
}

TEST_F(LabCli, EachSweepMemberRecordsItsOwnResolvedCase) {
  const ProcessResult r =
      lab(dss_case("csr = 0.2\n", "[sweep]\n\"stage.0.csr\" = [0.15, 0.25]\n"), {"--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const auto& [folder, csr] : {std::pair{"member-00", 0.15}, std::pair{"member-01", 0.25}}) {
    const auto run = read_json(out / folder / "run.json");
    EXPECT_DOUBLE_EQ(run["case"]["stage"][0]["csr"].get<double>(), csr) << folder;
    EXPECT_EQ(run["case"]["stage"][0]["max_cycles"], 3) << folder;  // the base case's value
    EXPECT_DOUBLE_EQ(run["case"]["stage"][0]["max_strain"].get<double>(), 0.5)
        << folder;  // default
  }
}

/// `timeout -s INT SECONDS liquefy ARGS...`: the signal goes to liquefy and then to its
/// whole process group, as from a terminal's Ctrl-C.
ProcessResult interrupt_after(double seconds, std::vector<std::string> args,
                              const std::vector<std::string>& env = {}) {
  std::vector<std::string> argv{"/usr/bin/timeout",   "--preserve-status",          "-s", "INT",
                                fmt_seconds(seconds), liquefy_executable().string()};
  argv.insert(argv.end(), args.begin(), args.end());
  return run_process(argv, env);
}

/// No file left under a .partial name, and run.json says interrupted.
void expect_finalised_interrupt(const ProcessResult& r, const fs::path& out) {
  EXPECT_EQ(r.exit_code, 130) << r.out << r.err;
  ASSERT_TRUE(fs::exists(out / "run.json")) << r.err;
  EXPECT_EQ(read_json(out / "run.json")["status"], "interrupted");
  for (const auto& entry : fs::recursive_directory_iterator(out)) {
    EXPECT_EQ(entry.path().string().find(".partial"), std::string::npos) << entry.path();
    EXPECT_EQ(entry.path().string().find(".tmp"), std::string::npos) << entry.path();
  }
}

TEST_F(LabCli, CtrlCThroughTimeoutAlwaysFinalisesALabRun) {
  write_text(case_file, dss_case(std::string("csr = 0.12\n") + kLong));
  for (const double after : {0.3, 0.6, 1.0}) {
    fs::remove_all(out);
    const ProcessResult r =
        interrupt_after(after, {"lab", case_file.string(), "--out", out.string(), "--quiet"});
    expect_finalised_interrupt(r, out);
    const auto rows = read_csv(out / "results.csv");
    EXPECT_GE(rows.size(), 2u) << "after " << after << " s";
  }
}

TEST_F(LabCli, InterruptedSweepWritesBlanksForMembersThatNeverRan) {
  write_text(case_file, dss_case(std::string("csr = 0.12\n") + kLong,
                                 "[sweep]\n\"stage.0.csr\" = [0.1, 0.11, 0.12, 0.13]\n"));
  const ProcessResult r = interrupt_after(
      0.8, {"lab", case_file.string(), "--out", out.string(), "--quiet"}, {"LIQUEFY_THREADS=1"});
  expect_finalised_interrupt(r, out);
  const auto rows = read_csv(out / "sweep.csv");
  ASSERT_EQ(rows.size(), 5u);
  const auto& header = rows[0];
  const auto column = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const std::size_t status = column("status");
  const std::size_t half_cycles = column("stage.0.half_cycles");
  ASSERT_LT(status, header.size());
  EXPECT_EQ(rows[1][status], "interrupted");
  for (std::size_t i = 2; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i][status], "not_run") << "member " << i - 1;
    EXPECT_EQ(rows[i][half_cycles], "") << "member " << i - 1;
    EXPECT_FALSE(fs::exists(out / fmt_member(i - 1))) << "member " << i - 1;
  }
  // The interrupted member's own folder is a valid interrupted run; its metrics are not in
  // sweep.csv (a partial count would pass for a result).
  EXPECT_EQ(rows[1][half_cycles], "");
  EXPECT_EQ(read_json(out / "member-00" / "run.json")["status"], "interrupted");
}

TEST(DemCli, APreparationEndsAtFullPercentWithTheSampleAsItsHeadline) {
  TempDir dir;
  const fs::path example = source_dir() / "examples" / "dem" / "10-prepare-mu015.toml";
  const fs::path out = dir / "out";
  const ProcessResult r = run_process(
      {liquefy_executable().string(), "dem", example.string(), "--reduced", "--out", out.string()},
      {"OMP_NUM_THREADS=1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string last = last_line(r.out);
  EXPECT_TRUE(contains_regex(last,
                             " — sample e = [0-9.]+, p = [0-9.]+ kPa, coordination number "
                             "z = [0-9.]+$"))
      << last;
  EXPECT_EQ(last.find("liquefied"), std::string::npos) << last;
  EXPECT_NE(r.out.find("dem preparation: 100.0%"), std::string::npos) << r.out;
}

TEST(DemCli, APreparationAtItsFloorSaysSoInRunJsonAndWarns) {
  // The reduced mu_s = 0.15 preparation with a spin threshold nothing reaches: the floor rule
  // prepares it, run.json flags it and carries the measures and one warning.
  TempDir dir;
  const fs::path example = source_dir() / "examples" / "dem" / "10-prepare-mu015.toml";
  const fs::path out = dir / "out";
  const ProcessResult r = run_process(
      {liquefy_executable().string(), "dem", example.string(), "--reduced", "--out", out.string(),
       "--set", "protocol.static_angular_speed_rad_per_s=1e-30", "--set",
       "protocol.static_floor_window_s=2e-4", "--set", "protocol.static_floor_max_ratio=1e300"},
      {"OMP_NUM_THREADS=1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto run = read_json(out / "run.json");
  const auto& q = run["summary"];
  EXPECT_EQ(q["prepared.at_floor"].get<double>(), 1.0) << run.dump(2);
  EXPECT_GT(q["prepared.mean_angular_speed_rad_per_s"].get<double>(), 1e-30);
  ASSERT_EQ(run["warnings"].size(), 1u) << run.dump(2);
  EXPECT_NE(run["warnings"][0].get<std::string>().find("prepared at its floor"), std::string::npos)
      << run["warnings"][0];
}

TEST(DemCli, AKilledRunHasEveryRowUpToItsLastCheckpointOnDisk) {
  // SIGKILL, no chance to finalise: the rows recorded before the checkpoint a resume starts
  // from are in dem.csv.partial (flushed with each checkpoint), so the joined parts have no
  // gap. One row every 2e-6 s and a checkpoint every 2e-4 s: 100 rows a checkpoint, far
  // fewer than the writer's own flush interval.
  TempDir dir;
  const fs::path example = source_dir() / "examples" / "dem" / "00-ci-small.toml";
  const fs::path out = dir / "out";
  const ProcessResult r = run_process(
      {"/usr/bin/timeout", "-s", "KILL", "4", liquefy_executable().string(), "dem",
       example.string(), "--out", out.string(), "--quiet", "--set", "protocol.max_cycles=1000",
       "--set", "output.record_interval_s=2e-6", "--set", "output.checkpoint_interval_s=2e-4"},
      {"OMP_NUM_THREADS=1"});
  if (r.exit_code == 0) GTEST_SKIP() << "finished within 4 s";
  ASSERT_EQ(r.exit_code, 137) << r.err;
  if (!fs::exists(out / "checkpoint.ckpt")) GTEST_SKIP() << "killed before the first checkpoint";
  liquefy::dem::Simulation sim(liquefy::dem::ContactParams{}, liquefy::dem::EngineOptions{});
  liquefy::dem::CheckpointExtras extras;
  liquefy::dem::load_checkpoint(out / "checkpoint.ckpt", sim, extras);
  const std::string text = read_text(out / "dem.csv.partial");
  const std::size_t end = text.rfind('\n');
  ASSERT_NE(end, std::string::npos) << "no row on disk; the checkpoint is at t = " << sim.time;
  const std::size_t begin = text.rfind('\n', end - 1);
  const double last_row_time = std::stod(text.substr(begin == std::string::npos ? 0 : begin + 1));
  EXPECT_GE(last_row_time, sim.time - 2 * 2e-6) << "checkpoint at t = " << sim.time;
}

TEST(DemCli, CtrlCThroughTimeoutAlwaysFinalisesADemRun) {
  TempDir dir;
  const fs::path example = source_dir() / "examples" / "dem" / "00-ci-small.toml";
  for (const double after : {0.5, 1.5}) {
    const fs::path out = dir / ("out-" + fmt_seconds(after));
    const ProcessResult r = interrupt_after(
        after, {"dem", example.string(), "--out", out.string(), "--quiet"}, {"OMP_NUM_THREADS=1"});
    if (r.exit_code == 0) continue;  // finished first (a fast machine): nothing to check
    expect_finalised_interrupt(r, out);
  }
}

}  // namespace
}  // namespace liquefy::app::testing
