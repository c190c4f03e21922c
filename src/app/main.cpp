// The liquefy executable: a CLI built from whatever commands registered themselves
// (command.hpp); exit codes are documented in docs/cli.md and defined in runner.hpp.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <iostream>

#include "app/command.hpp"
#include "app/runner.hpp"
#include "liquefy/version.hpp"

int main(int argc, char** argv) {
  using namespace liquefy::app;
  int exit_code = kExitOk;
  try {
    CLI::App app{"Liquefy: multi-scale modelling of cyclic shearing and liquefaction of sands"};
    app.set_version_flag("--version", fmt::format("liquefy {} (git {})", liquefy::kVersion,
                                                  liquefy::kGitHash));
    app.add_flag("--quiet,-q")->description(
        "no progress or summary on stdout (errors still go to stderr)");
    app.require_subcommand(1);
    for (const CaseCommand& command : case_commands()) add_case_subcommand(app, command, exit_code);
    for (const FreeCommand& command : free_commands()) {
      CLI::App* sub = app.add_subcommand(command.name, command.description);
      command.setup(*sub, exit_code);
    }
    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      // --help and --version arrive here as "successes"; every real usage error is bad input.
      const int code = app.exit(e);
      return code == 0 ? kExitOk : kExitInputError;
    }
  } catch (...) {
    return report_current_exception(std::cerr);
  }
  return exit_code;
}
