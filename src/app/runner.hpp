#pragma once
// The run lifecycle shared by every case command (`liquefy <cmd> CASE.toml ...`) and by
// `liquefy verify`: output folder, case loading with overrides, run.json before and after,
// SIGINT, [[check]] evaluation and the mapping of every outcome to an exit code.

#include <CLI/CLI.hpp>

#include <chrono>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "app/command.hpp"
#include "core/cancel.hpp"
#include "io/case_file.hpp"
#include "io/check.hpp"
#include "io/run_manifest.hpp"

namespace liquefy::app {

/// Process exit codes of every liquefy command (documented in docs/cli.md).
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;       ///< numerical, I/O or internal error
inline constexpr int kExitInputError = 2;    ///< bad case file, option or output folder
inline constexpr int kExitChecksFailed = 3;  ///< the run completed but a [[check]] failed
/// Stopped by a repeated signal, or interrupted and then unable to finalise its output.
inline constexpr int kExitAbandoned = cancel::kExitAbandoned;
inline constexpr int kExitInterrupted = 130;  ///< SIGINT / SIGTERM (128 + SIGINT, shell convention)

struct CaseRunRequest {
  std::filesystem::path case_file;
  std::vector<std::string> overrides;  ///< `--set key=value`, applied after [reduced] ones
  std::filesystem::path out_dir;       ///< empty: default_out_dir(case name, now)
  bool quiet = false;
  bool reduced = false;  ///< apply the case's `[reduced] set = [...]` overrides
  /// Reuse an `out_dir` that holds an earlier run: emptied first. Without it such a folder
  /// is refused (a new run must never mix with an old one's files).
  bool force = false;
};

struct CaseRunOutcome {
  int exit_code = kExitOk;
  io::RunStatus status = io::RunStatus::running;
  std::filesystem::path out_dir;  ///< empty when the run never got an output folder
  std::string error_message;      ///< what went wrong, as printed on stderr
  int checks_passed = 0;
  int checks_failed = 0;
  int checks_skipped = 0;  ///< full-size-only checks in a reduced run
  double wall_seconds = 0.0;
};

/// The case's `[reduced] set = ["key=value", ...]` overrides (empty without [reduced]); input
/// error when the entry is not an array of such strings.
std::vector<std::string> reduced_overrides(const io::CaseFile& case_file);

/// What run_case reads before it touches the output folder: the `command` key, `[reduced]`,
/// the `[[check]]` entries and, through `command.read_case`, the command's whole case (a check
/// on a quantity the command cannot report is an input error). Returns the checks. Throws
/// liquefy::Error; bad input is ErrorKind::input. Computes nothing and writes nothing (the
/// case-reader fuzzer, fuzz/case_reader.cpp, drives it with arbitrary text).
std::vector<io::CheckSpec> read_whole_case(const CaseCommand& command, io::CaseFile& case_file);

/// Runs one case through `command`: everything the command's handler does not do itself.
/// Never throws; messages go to `out` (summary, unless quiet) and `err` (errors).
CaseRunOutcome run_case(const CaseCommand& command, const CaseRunRequest& request,
                        std::ostream& out, std::ostream& err);

/// `runs/<case-name>-<YYYYmmdd-HHMMSS>` (UTC) relative to the working directory; a suffix
/// `-2`, `-3`, ... keeps two runs started in the same second apart.
std::filesystem::path default_out_dir(const std::string& case_name,
                                      std::chrono::system_clock::time_point when);

/// `YYYYmmdd-HHMMSS` in UTC, as used in default folder names.
std::string timestamp_for_path(std::chrono::system_clock::time_point when);

/// The case command a case file belongs to: its top-level `command = "..."` key when present,
/// else the name of its folder (`examples/lab/x.toml` → "lab"). Input error when the file
/// cannot be read or parsed, or names no registered command.
const CaseCommand& command_for_case_file(const std::filesystem::path& case_file);
const CaseCommand* find_case_command(const std::string& name);

/// Adds `name CASE.toml [--set k=v]... [--out DIR] [--force] [--reduced] [--quiet]` to
/// `app`; the callback stores the run's exit code in `exit_code`.
CLI::App* add_case_subcommand(CLI::App& app, const CaseCommand& command, int& exit_code);

/// True when `--quiet` was given to `sub` or to any of its parents (the global flag).
bool quiet_requested(const CLI::App& sub);

struct VerifyRequest {
  std::vector<std::filesystem::path> cases;  ///< case files (folders already expanded)
  std::filesystem::path out_root;            ///< one sub-folder per case: <folder>-<stem>
  bool reduced = false;
  bool quiet = false;  ///< only failures and the final line
};

struct VerifyResult {
  int passed = 0;
  int failed = 0;
  bool interrupted = false;
  int exit_code = kExitOk;  ///< 0 only when every case passed; 130 when interrupted
};

/// Runs each case through the command it names (command_for_case_file), printing one line
/// per case (PASS/FAIL, wall time, checks) and then exactly "N passed, M failed".
VerifyResult verify_cases(const VerifyRequest& request, std::ostream& out, std::ostream& err);

/// Case files under `path`: the file itself, or every *.toml below a folder (sorted).
/// Input error when `path` does not exist.
std::vector<std::filesystem::path> expand_case_paths(const std::filesystem::path& path);

/// Maps the exception being handled (call inside a catch block) to a message on `err` and an
/// exit code: liquefy::Error by kind, bad_alloc and anything else as 1.
/// An input error found while reading `case_file` is reported as the case's likely typo
/// instead, when it has one (io::CaseFile::likely_typo). Other exceptions are internal errors.
int report_current_exception(std::ostream& err, std::string* message = nullptr,
                             const io::CaseFile* case_file = nullptr);

}  // namespace liquefy::app
