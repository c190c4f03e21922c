// Ctrl-C on a running `liquefy dem` (a real child process): exit code 130, dem.csv finalized
// under its final name with complete numeric rows, and a checkpoint that loads at the state
// of the last row and from which a new run continues.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "dem/checkpoint.hpp"

extern char** environ;

using namespace liquefy::dem;

namespace {
namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("liquefy_dem_signal_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// A 64-sphere soft sample whose shearing never stops by itself (many cycles).
std::string long_case(const std::string& sample) {
  return sample + R"(
[contact]
k_n_n_per_m = 1e5

[engine]
dt_fraction = 0.02

[protocol]
sigma_w_kpa = 100
mu_compress = 0.3
servo_max_speed_m_per_s = 0.5
static_speed_m_per_s = 1e-4
static_angular_speed_rad_per_s = 0.1
static_average = "touching"
rest_rattlers = false
static_sliding_fraction = 0.05
v_z_m_per_s = 0.02
q_amp_kpa = 10
max_cycles = 100000

[output]
record_interval_s = 1e-5
vtk_interval_s = 0
)";
}

pid_t spawn(const std::vector<std::string>& argv) {
  std::vector<std::string> storage = argv;
  std::vector<char*> args;
  for (std::string& s : storage) args.push_back(s.data());
  args.push_back(nullptr);
  pid_t pid = 0;
  EXPECT_EQ(posix_spawn(&pid, args[0], nullptr, nullptr, args.data(), environ), 0);
  return pid;
}

int wait_exit_code(pid_t pid) {
  int status = 0;
  EXPECT_EQ(::waitpid(pid, &status, 0), pid);
  EXPECT_TRUE(WIFEXITED(status)) << "child died from signal " << WTERMSIG(status);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::vector<std::vector<std::string>> read_csv(const fs::path& path) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

TEST(Signal, CtrlCWritesACheckpointThatRestartsAndFinalizesTheCsv) {
  const fs::path dir = temp_dir("run");
  {
    std::ofstream(dir / "long.toml")
        << long_case("[sample]\nsource = \"lattice\"\nlattice = [4, 4, 4]\nseed = 3\n");
  }
  const fs::path out = dir / "out";
  const pid_t pid = spawn(
      {LIQUEFY_EXECUTABLE, "dem", (dir / "long.toml").string(), "--out", out.string(), "--quiet"});

  // Interrupt once rows are demonstrably being written.
  const fs::path partial = out / "dem.csv.partial";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  bool writing = false;
  while (std::chrono::steady_clock::now() < deadline) {
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, WNOHANG), 0) << "the child ended before the interrupt";
    std::error_code ec;
    if (fs::exists(partial, ec) && fs::file_size(partial, ec) > 20000) {
      writing = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(writing) << "the child never wrote rows to " << partial;
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  EXPECT_EQ(wait_exit_code(pid), 130);

  EXPECT_FALSE(fs::exists(partial));
  const auto rows = read_csv(out / "dem.csv");
  ASSERT_GE(rows.size(), 3u);
  ASSERT_EQ(rows[0].front(), "time_s");
  for (std::size_t i = 1; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].size(), rows[0].size()) << "row " << i;
    for (const std::string& cell : rows[i]) {
      std::size_t used = 0;
      EXPECT_NO_THROW((void)std::stod(cell, &used)) << "row " << i << ": '" << cell << "'";
      EXPECT_EQ(used, cell.size()) << "row " << i << ": '" << cell << "'";
    }
  }
  const double last_time = std::stod(rows.back().front());

  // The checkpoint holds the state of the last row.
  const fs::path ckpt = out / "checkpoint.ckpt";
  ASSERT_TRUE(fs::exists(ckpt));
  Simulation restored(ContactParams{}, {.dt = 1.0, .skin = 1.0, .threads = 1});
  CheckpointExtras extras;
  load_checkpoint(ckpt, restored, extras);
  EXPECT_EQ(restored.particles.size(), 64u);
  EXPECT_GT(restored.time, 0.0);
  EXPECT_NEAR(restored.time, last_time, 1e-9 * last_time);

  // A run from it continues (to a stop a little later in the shearing phase) and exits 0.
  std::ofstream(dir / "restart.toml")
      << long_case("[sample]\nsource = \"checkpoint\"\nfile = \"" + ckpt.string() + "\"\n") << "\n";
  {
    std::ifstream in(dir / "restart.toml");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto at = text.find("max_cycles = 100000");
    ASSERT_NE(at, std::string::npos);
    text.replace(at, std::string("max_cycles = 100000").size(),
                 "max_cycles = 100000\nmax_shear_time_s = 2e-4");
    std::ofstream(dir / "restart.toml") << text;
  }
  const fs::path out2 = dir / "out2";
  const pid_t again = spawn({LIQUEFY_EXECUTABLE, "dem", (dir / "restart.toml").string(), "--out",
                             out2.string(), "--quiet"});
  EXPECT_EQ(wait_exit_code(again), 0);
  const auto rows2 = read_csv(out2 / "dem.csv");
  ASSERT_GE(rows2.size(), 2u);
  EXPECT_GT(std::stod(rows2.back().front()), restored.time);
  fs::remove_all(dir);
}

}  // namespace
