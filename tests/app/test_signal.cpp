// SIGINT on a running case: a separate process (this test binary in child mode) is
// interrupted while it writes rows; the partial output it leaves must be valid.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "core/cancel.hpp"
#include "support.hpp"

extern char** environ;

namespace liquefy::app::testing {
namespace {
namespace fs = std::filesystem;

/// A child running `case_text` through the series command, started and waited for.
struct Child {
  TempDir dir;
  fs::path out = dir / "out";
  fs::path partial = out / "series.csv.partial";
  pid_t pid = 0;

  explicit Child(const std::string& case_text, const char* mode = "--child-run") {
    const fs::path case_file = dir / "long.toml";
    write_text(case_file, case_text);
    std::vector<std::string> args_storage{fs::read_symlink("/proc/self/exe").string(), mode,
                                          case_file.string(), out.string()};
    std::vector<char*> args;
    for (std::string& s : args_storage) args.push_back(s.data());
    args.push_back(nullptr);
    if (posix_spawn(&pid, args[0], nullptr, nullptr, args.data(), environ) != 0) pid = 0;
  }
  /// Until the child is demonstrably inside the handler: rows are being written.
  bool wait_until_writing() const {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (std::chrono::steady_clock::now() < deadline) {
      std::error_code ec;
      if (fs::exists(partial, ec) && fs::file_size(partial, ec) > 200) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  }
  /// Exit code (128 + signal when killed by one).
  int wait() const {
    int status = 0;
    if (::waitpid(pid, &status, 0) != pid) return -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
};

TEST(Signal, InterruptedRunLeavesFinalizedCsvAndInterruptedManifest) {
  Child child("[series]\ne0 = 0.7\nrows = 100000\ndelay_ms = 2\n");
  ASSERT_NE(child.pid, 0);
  const fs::path& out = child.out;
  const fs::path& partial = child.partial;
  ASSERT_TRUE(child.wait_until_writing()) << "the child never started writing " << partial;
  ASSERT_EQ(::kill(child.pid, SIGINT), 0);
  EXPECT_EQ(child.wait(), 130);

  const nlohmann::json run = read_json(out / "run.json");
  EXPECT_EQ(run["status"], "interrupted");
  EXPECT_FALSE(run["error"].get<std::string>().empty());
  EXPECT_GT(run["wall_time_s"].get<double>(), 0.0);

  // Finalized under its final name: no partial left, every row complete and numeric, and
  // fewer rows than asked for (it really was cut short).
  EXPECT_FALSE(fs::exists(partial));
  const auto rows = read_csv(out / "series.csv");
  ASSERT_GE(rows.size(), 2u);
  EXPECT_EQ(rows[0], (std::vector<std::string>{"time_s", "p_kpa", "e"}));
  for (std::size_t i = 1; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].size(), 3u) << "row " << i;
    for (const std::string& cell : rows[i]) {
      std::size_t used = 0;
      EXPECT_NO_THROW((void)std::stod(cell, &used)) << cell;
      EXPECT_EQ(used, cell.size()) << "row " << i << ": '" << cell << "'";
    }
  }
  EXPECT_LT(rows.size() - 1, 100000u);
  // Checks are not evaluated on an interrupted run.
  EXPECT_FALSE(fs::exists(out / "checks.json"));
}

// `timeout -s INT` signals the child and then its process group: the same signal twice in a
// row. Neither that nor a second Ctrl-C while the output is being finalised may lose it.
TEST(Signal, RepeatedSignalDuringFinalisationStillFinalises) {
  Child child("[series]\ne0 = 0.7\nrows = 100000\ndelay_ms = 2\nfinalise_ms = 800\n");
  ASSERT_NE(child.pid, 0);
  ASSERT_TRUE(child.wait_until_writing());
  ASSERT_EQ(::kill(child.pid, SIGINT), 0);
  ASSERT_EQ(::kill(child.pid, SIGINT), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // now inside the pause
  ASSERT_EQ(::kill(child.pid, SIGTERM), 0);
  EXPECT_EQ(child.wait(), 130);
  EXPECT_EQ(read_json(child.out / "run.json")["status"], "interrupted");
  EXPECT_FALSE(fs::exists(child.partial));
  EXPECT_TRUE(fs::exists(child.out / "series.csv"));
}

// A repeat well after the first signal means "stop now": the run says in its exit code that
// it could not finalise, and its folder shows it (run.json still running, the .partial file).
TEST(Signal, LateRepeatStopsAtOnceWithTheAbandonedExitCode) {
  Child child("[series]\ne0 = 0.7\nrows = 100000\ndelay_ms = 2\nfinalise_ms = 20000\n");
  ASSERT_NE(child.pid, 0);
  ASSERT_TRUE(child.wait_until_writing());
  ASSERT_EQ(::kill(child.pid, SIGINT), 0);
  std::this_thread::sleep_for(std::chrono::duration<double>(cancel::kRepeatGraceSeconds + 0.5));
  ASSERT_EQ(::kill(child.pid, SIGINT), 0);
  EXPECT_EQ(child.wait(), kExitAbandoned);
  EXPECT_EQ(read_json(child.out / "run.json")["status"], "running");
  EXPECT_TRUE(fs::exists(child.partial));
}

// Run from an embedding interpreter (Python), the same late repeat must not exit the process
// (it would take the user's session with it): the run finalises as after a single signal.
TEST(Signal, ALateRepeatInAnEmbeddedRunOnlyAsksAgain) {
  Child child("[series]\ne0 = 0.7\nrows = 100000\ndelay_ms = 2\nfinalise_ms = 5000\n",
              "--child-run-embedded");
  ASSERT_NE(child.pid, 0);
  ASSERT_TRUE(child.wait_until_writing());
  ASSERT_EQ(::kill(child.pid, SIGINT), 0);
  std::this_thread::sleep_for(std::chrono::duration<double>(cancel::kRepeatGraceSeconds + 0.5));
  ASSERT_EQ(::kill(child.pid, SIGINT), 0);
  EXPECT_EQ(child.wait(), 130);
  EXPECT_EQ(read_json(child.out / "run.json")["status"], "interrupted");
  EXPECT_FALSE(fs::exists(child.partial));
}

}  // namespace
}  // namespace liquefy::app::testing
