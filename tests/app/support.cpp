#include "support.hpp"

#include <fcntl.h>
#include <regex.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "core/cancel.hpp"
#include "io/csv.hpp"

extern char** environ;

namespace liquefy::app::testing {
namespace fs = std::filesystem;

namespace {
struct Series {
  double e0, p0_kpa;
  long long rows, delay_ms, finalise_ms;
};

Series read_series(io::CaseFile& file) {
  io::TableReader root = file.root();
  io::TableReader series = root.table("series");
  Series s{};
  s.e0 = series.real("e0", io::Range::positive());
  s.p0_kpa = series.real("p0_kpa", io::Range::positive(), 100.0);
  series.warn_outside("p0_kpa", s.p0_kpa, io::Range::closed(1.0, 1000.0), "not a soil stress");
  s.rows = series.integer("rows", 1, 1'000'000'000, 5);
  s.delay_ms = series.integer("delay_ms", 0, 10'000, 0);
  s.finalise_ms = series.integer("finalise_ms", 0, 100'000, 0);
  series.finish();
  root.finish();
  return s;
}
}  // namespace

CaseCommand series_command() {
  return CaseCommand{
      .name = "series",
      .description = "test-only: writes a small time series",
      .result_type = kSeriesResultType,
      .run =
          [](RunContext& context) {
            const Series s = read_series(context.case_file);
            io::CsvWriter csv(context.out_dir / "series.csv", {"time_s", "p_kpa", "e"},
                              /*flush_every_rows=*/1);
            double p = s.p0_kpa;
            double e = s.e0;
            for (long long i = 0; i < s.rows && !cancel::requested(); ++i) {
              const double t = static_cast<double>(i) * 0.1;
              p = s.p0_kpa * (1.0 + 0.1 * std::sin(t));
              e = s.e0 - 1e-3 * t;
              csv.row({t, p, e});
              if (s.delay_ms > 0)
                std::this_thread::sleep_for(std::chrono::milliseconds(s.delay_ms));
            }
            // A slow finalisation (a large file to flush), for the repeated-signal tests.
            if (s.finalise_ms > 0)
              std::this_thread::sleep_for(std::chrono::milliseconds(s.finalise_ms));
            csv.finalize();
            context.quantities["final.p_kpa"] = p;
            context.quantities["final.e"] = e;
            context.manifest.extra_json = nlohmann::json{{"rows", csv.rows()}}.dump();
          },
      .read_case = [](io::CaseFile& file) -> std::optional<std::vector<std::string>> {
        (void)read_series(file);
        return std::vector<std::string>{"final.p_kpa", "final.e", "stage.0.gamma_sa.<n>"};
      },
      .example_override = "series.rows=3",
  };
}

namespace {
std::atomic<int> g_temp_counter{0};
}

TempDir::TempDir() {
  path = fs::temp_directory_path() / ("liquefy-app-test-" + std::to_string(::getpid()) + "-" +
                                      std::to_string(g_temp_counter++));
  fs::remove_all(path);
  fs::create_directories(path);
}
TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path, ec);
}

void write_text(const fs::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + file.string());
}

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + file.string());
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

nlohmann::json read_json(const fs::path& file) {
  return nlohmann::json::parse(read_text(file));
}

std::vector<std::vector<std::string>> read_csv(const fs::path& file) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(read_text(file));
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::istringstream cells(line);
    std::string cell;
    while (std::getline(cells, cell, ',')) fields.push_back(cell);
    rows.push_back(fields);
  }
  return rows;
}

ProcessResult run_process(const std::vector<std::string>& argv,
                          const std::vector<std::string>& extra_env) {
  // Output goes to temporary files rather than pipes, so a chatty child cannot block on a
  // full pipe while we wait for it.
  TempDir capture;
  const fs::path out_file = capture / "stdout";
  const fs::path err_file = capture / "stderr";
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  posix_spawn_file_actions_addopen(&actions, 2, err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);

  std::vector<std::string> env_storage(extra_env);
  for (char** e = environ; *e != nullptr; ++e) env_storage.emplace_back(*e);
  std::vector<char*> env;
  for (std::string& s : env_storage) env.push_back(s.data());
  env.push_back(nullptr);
  std::vector<std::string> args_storage(argv);
  std::vector<char*> args;
  for (std::string& s : args_storage) args.push_back(s.data());
  args.push_back(nullptr);

  ProcessResult result;
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, args[0], &actions, nullptr, args.data(), env.data());
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw std::runtime_error("cannot start " + argv[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  result.out = read_text(out_file);
  result.err = read_text(err_file);
  return result;
}

bool contains_regex(const std::string& text, const std::string& pattern) {
  regex_t compiled;
  if (regcomp(&compiled, pattern.c_str(), REG_EXTENDED | REG_NOSUB) != 0) {
    throw std::runtime_error("bad test pattern: " + pattern);
  }
  const bool found = regexec(&compiled, text.c_str(), 0, nullptr, 0) == 0;
  regfree(&compiled);
  return found;
}

fs::path source_dir() {
  const char* dir = std::getenv("LIQUEFY_SOURCE_DIR");
  return dir != nullptr ? fs::path(dir) : fs::current_path();
}

fs::path liquefy_executable() {
  return LIQUEFY_EXECUTABLE;
}

std::string fmt_seconds(double seconds) {
  std::ostringstream s;
  s << seconds;
  return s.str();
}

std::string fmt_member(std::size_t index) {
  return (index < 10 ? "member-0" : "member-") + std::to_string(index);
}

}  // namespace liquefy::app::testing
