// SIGINT on a running case: a separate process (this test binary in child mode) is
// interrupted while it writes rows; the partial output it leaves must be valid.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "support.hpp"

extern char** environ;

namespace liquefy::app::testing {
namespace {
namespace fs = std::filesystem;

TEST(Signal, InterruptedRunLeavesFinalizedCsvAndInterruptedManifest) {
  TempDir dir;
  const fs::path case_file = dir / "long.toml";
  write_text(case_file, "[series]\ne0 = 0.7\nrows = 100000\ndelay_ms = 2\n");
  const fs::path out = dir / "out";

  std::vector<std::string> args_storage{fs::read_symlink("/proc/self/exe").string(),
                                        "--child-run", case_file.string(), out.string()};
  std::vector<char*> args;
  for (std::string& s : args_storage) args.push_back(s.data());
  args.push_back(nullptr);
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, args[0], nullptr, nullptr, args.data(), environ), 0);

  // Wait until the child is demonstrably inside the handler: rows are being written.
  const fs::path partial = out / "series.csv.partial";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  bool writing = false;
  while (std::chrono::steady_clock::now() < deadline) {
    std::error_code ec;
    if (fs::exists(partial, ec) && fs::file_size(partial, ec) > 200) {
      writing = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(writing) << "the child never started writing " << partial;
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "child died from signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 130);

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

}  // namespace
}  // namespace liquefy::app::testing
