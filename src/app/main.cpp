// The liquefy executable: a CLI built from whatever commands registered themselves
// (command.hpp); exit codes are documented in docs/cli.md and defined in runner.hpp.
#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include <unistd.h>

#include <cstdlib>
#include <iostream>

#include "app/command.hpp"
#include "app/runner.hpp"
#include "liquefy/version.hpp"

namespace {

// OpenMP threads that wait by spinning (libgomp's default spins ~300 000 times before it
// sleeps) burn a core each between parallel regions; on a machine whose cores are busy with
// other work, 2 spinning threads ran 7-14 times slower than one (measured:
// docs/studies/2026-12-22-threads-on-a-shared-machine.md). Passive waiting removes most of
// that; the continuum also drops to one thread when the cores are busy (cmd_continuum.cpp).
// libgomp reads OMP_WAIT_POLICY once, when it is loaded, before main: so the default is set by
// running this program again with it set. A user's own OMP_WAIT_POLICY or GOMP_SPINCOUNT is
// kept.
void wait_passively_by_default(char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") != nullptr || std::getenv("GOMP_SPINCOUNT") != nullptr) {
    return;
  }
  if (setenv("OMP_WAIT_POLICY", "passive", 1) != 0) return;
  execv("/proc/self/exe", argv);
  // exec failed (no /proc): run on with libgomp's default.
}

}  // namespace

int main(int argc, char** argv) {
  wait_passively_by_default(argv);
  using namespace liquefy::app;
  int exit_code = kExitOk;
  try {
    CLI::App app{"Liquefy: multi-scale modelling of cyclic shearing and liquefaction of sands"};
    app.set_version_flag("--version",
                         fmt::format("liquefy {} (git {})", liquefy::kVersion, liquefy::kGitHash));
    app.add_flag("--quiet,-q")
        ->description("no progress or summary on stdout (errors still go to stderr)");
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
