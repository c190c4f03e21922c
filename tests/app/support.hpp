#pragma once
// Test-only case command and helpers shared by the app tests. The "series" command is
// registered in the test binary only; it is not a user subcommand of liquefy.

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "app/command.hpp"
#include "app/runner.hpp"

namespace liquefy::app::testing {

/// Result type of the test command; tests/app/fixtures/figures/test_series.py declares its
/// figures.
inline constexpr const char* kSeriesResultType = "test_series";

/// `[series] e0 (void ratio, > 0, required), p0_kpa (> 0, default 100; warns outside
/// [1, 1000]), rows (>= 1, default 5), delay_ms (default 0), finalise_ms (a pause before the
/// CSV is finalised, default 0)`; writes series.csv (time_s, p_kpa, e) row by row, polling
/// the cancellation flag between rows, and publishes final.p_kpa / final.e (read_case lists
/// those and the pattern stage.0.gamma_sa.<n>, never reported).
CaseCommand series_command();

/// A fresh empty folder under the system temp dir, removed by the destructor.
struct TempDir {
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::filesystem::path path;
  std::filesystem::path operator/(const std::string& name) const { return path / name; }
};

void write_text(const std::filesystem::path& file, const std::string& text);
std::string read_text(const std::filesystem::path& file);
nlohmann::json read_json(const std::filesystem::path& file);
/// Rows of a CSV file: header first, each row split on commas.
std::vector<std::vector<std::string>> read_csv(const std::filesystem::path& file);

/// Runs `argv` (argv[0] is the executable path) with extra environment entries, capturing
/// stdout and stderr; returns the exit status (128 + signal when killed).
struct ProcessResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};
ProcessResult run_process(const std::vector<std::string>& argv,
                          const std::vector<std::string>& extra_env = {});

/// POSIX extended regular expression search (std::regex trips GCC 12's
/// -Wmaybe-uninitialized under the sanitizers).
bool contains_regex(const std::string& text, const std::string& pattern);

/// "0.5" for 0.5 (timeout(1) arguments, folder names).
std::string fmt_seconds(double seconds);
/// "member-03": a sweep member's folder.
std::string fmt_member(std::size_t index);

/// The liquefy executable of this build tree.
std::filesystem::path liquefy_executable();
std::filesystem::path source_dir();

}  // namespace liquefy::app::testing
