// `liquefy verify [--reduced] [PATHS...]`: the examples are the regression suite. Each case
// runs through the command its folder (or `command = "..."` key) names, with its [[check]]s.
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "app/command.hpp"
#include "app/runner.hpp"

namespace liquefy::app {
namespace {
namespace fs = std::filesystem;

/// Every examples/<command>/<case>.toml of the source tree: the default set.
std::vector<fs::path> default_examples() {
  const fs::path examples = fs::path(LIQUEFY_SOURCE_DIR) / "examples";
  std::vector<fs::path> files;
  std::error_code ec;
  if (!fs::is_directory(examples, ec)) return files;
  for (const auto& folder : fs::directory_iterator(examples)) {
    if (!folder.is_directory()) continue;
    for (const auto& entry : fs::directory_iterator(folder.path())) {
      if (entry.is_regular_file() && entry.path().extension() == ".toml") {
        files.push_back(entry.path());
      }
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

const Registrar registrar{FreeCommand{
    .name = "verify",
    .description = "run the example case files with their checks (default: examples/*/*.toml)",
    .setup =
        [](CLI::App& sub, int& exit_code) {
          struct Options {
            std::vector<std::string> paths;
            std::string out_root;
            bool reduced = false;
          };
          auto options = std::make_shared<Options>();
          sub.add_option("paths", options->paths, "case files or folders of case files");
          sub.add_flag("--reduced", options->reduced,
                       "apply each case's [reduced] overrides (the size CI runs)");
          sub.add_option("--out", options->out_root,
                         "folder for the runs (default runs/verify-<timestamp>)")
              ->type_name("DIR");
          sub.add_flag("--quiet,-q")->description("print only failures and the final line");
          sub.callback([&sub, options, &exit_code] {
            try {
              VerifyRequest request;
              request.reduced = options->reduced;
              request.quiet = quiet_requested(sub);
              request.out_root =
                  options->out_root.empty()
                      ? fs::path("runs") /
                            ("verify-" + timestamp_for_path(std::chrono::system_clock::now()))
                      : fs::path(options->out_root);
              if (options->paths.empty()) {
                request.cases = default_examples();
              } else {
                for (const std::string& p : options->paths) {
                  for (fs::path& file : expand_case_paths(p))
                    request.cases.push_back(std::move(file));
                }
              }
              exit_code = verify_cases(request, std::cout, std::cerr).exit_code;
            } catch (...) {
              exit_code = report_current_exception(std::cerr);
            }
          });
        },
}};

}  // namespace
}  // namespace liquefy::app
