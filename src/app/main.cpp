#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "liquefy/version.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Liquefy: multi-scale modelling of cyclic shearing and liquefaction of sands"};
  app.set_version_flag("--version", fmt::format("liquefy {} ({})", liquefy::kVersion,
                                                liquefy::kGitHash));
  CLI11_PARSE(app, argc, argv);
  return 0;
}
