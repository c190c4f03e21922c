#pragma once
// Subcommands register themselves from their own cmd_<name>.cpp (compiled straight into the
// executable, so static registrars are never dropped by the linker). main.cpp only builds the
// CLI from the registry; adding a command touches no shared file.

#include <CLI/CLI.hpp>

#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "io/case_file.hpp"
#include "io/run_manifest.hpp"

namespace liquefy::app {

/// What a case command's handler gets. The runner has already created `out_dir`, written
/// run.json (status running) and a copy of the resolved case; it writes the final run.json
/// after the handler returns or throws. A handler polls cancel::requested() between steps
/// and, when set, finalizes what it has written and returns: the runner records
/// "interrupted" and exits with 130.
struct RunContext {
  io::CaseFile& case_file;
  std::filesystem::path out_dir;
  bool quiet = false;
  io::RunManifest& manifest;  ///< the handler may set result_type and extra_json
  /// Scalar results by dotted name ("stage.0.cycles_to_gamma_sa_3pct", "final.l", ...) that
  /// the case's [[check]] entries refer to. A quantity that was not reached is simply absent
  /// (a check on it then fails with "not reached"), never a made-up number.
  std::map<std::string, double> quantities;
  /// Warnings the handler found beyond the case file's own (e.g. of sweep members); they go
  /// to run.json with the case file's.
  std::vector<std::string> warnings;
  /// The results an engineer reads first ("initial liquefaction at N = 5.5, final r_u =
  /// 0.99"): the runner's final line ends with it.
  std::string headline;
};

/// `liquefy <name> CASE.toml [--set key=value]... [--out DIR] [--quiet]`
///
/// The runner owns the case keys common to every command, reading them before the handler so
/// the handler's own `root.finish()` accepts them:
///   [reduced] set = ["stage.0.max_cycles=2", ...]   overrides applied by `liquefy verify
///   --reduced`
///                                                  (how CI runs an example at reduced size)
///   [[check]] ...                                   evaluated after the handler from `quantities`
///                                                  and result CSVs; written to checks.json;
///                                                  any failure makes the exit code 3.
struct CaseCommand {
  std::string name;
  std::string description;
  std::string result_type;  ///< default RunManifest::result_type (plots pick figures by it)
  std::function<void(RunContext&)> run;
  /// Optional: reads and validates the whole case without computing anything, before the
  /// output folder is touched, and returns the name of every scalar quantity the run can
  /// report (a segment `<n>` stands for any index: "stage.0.gamma_sa.<n>"). A [[check]] on
  /// a name outside the list is then an input error up front. nullopt: names not known in
  /// advance (checks on absent quantities then read "not reached").
  std::function<std::optional<std::vector<std::string>>(io::CaseFile&)> read_case;
  /// A `--set` that is valid for this command's cases, shown in `--help`.
  std::string example_override;
  /// The command continues an earlier run of itself in the same --out folder (calibrate
  /// answers the optimizer from its evaluations.csv), so a folder holding one is accepted
  /// without --force (which still empties it: a fresh start).
  bool resumes_in_out_dir = false;
};

/// A command with its own options (presets, plot, verify...). `setup` adds options and a
/// callback to the given subcommand; the callback returns the process exit code through
/// `exit_code`.
struct FreeCommand {
  std::string name;
  std::string description;
  std::function<void(CLI::App& sub, int& exit_code)> setup;
};

void register_case_command(CaseCommand command);
void register_free_command(FreeCommand command);
const std::vector<CaseCommand>& case_commands();
const std::vector<FreeCommand>& free_commands();

/// Use at namespace scope in cmd_<name>.cpp:
///   static const liquefy::app::Registrar registrar{liquefy::app::CaseCommand{...}};
struct Registrar {
  explicit Registrar(CaseCommand command) { register_case_command(std::move(command)); }
  explicit Registrar(FreeCommand command) { register_free_command(std::move(command)); }
};

}  // namespace liquefy::app
