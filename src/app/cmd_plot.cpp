// `liquefy plot DIR [--out FIGDIR]`: the figures themselves are Python (python/liquefy_plot),
// run with Debian's interpreter, whose matplotlib and numpy come from apt (scripts/setup);
// a python3 earlier on PATH (pyenv, venv) may lack them.
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "app/command.hpp"
#include "app/runner.hpp"
#include "core/error.hpp"

extern char** environ;

namespace liquefy::app {
namespace {
namespace fs = std::filesystem;

constexpr const char* kPython = "/usr/bin/python3";

fs::path python_package_dir() {
  if (const char* dir = std::getenv("LIQUEFY_PYTHON_DIR"); dir != nullptr && *dir != '\0') {
    return dir;
  }
  return fs::path(LIQUEFY_SOURCE_DIR) / "python";
}

int run_plot(const fs::path& results_dir, const std::string& figures_dir) {
  std::error_code ec;
  if (!fs::is_directory(results_dir, ec)) {
    throw input_error("not a results folder (no such folder)", {.file = results_dir.string()});
  }
  const fs::path package = python_package_dir();
  if (!fs::is_regular_file(package / "liquefy_plot" / "__init__.py", ec)) {
    throw Error(ErrorKind::io,
                "the liquefy_plot package is not there (set LIQUEFY_PYTHON_DIR to the "
                "repository's python/ folder)",
                {.file = package.string()});
  }
  if (access(kPython, X_OK) != 0) {
    throw Error(ErrorKind::io, "Debian's python3 is needed for plots (run scripts/setup)",
                {.file = kPython});
  }

  std::vector<std::string> args{kPython, "-m", "liquefy_plot", results_dir.string()};
  if (!figures_dir.empty()) {
    args.emplace_back("--out");
    args.push_back(figures_dir);
  }
  std::string python_path = "PYTHONPATH=" + package.string();
  std::vector<std::string> env_storage{"MPLBACKEND=Agg",
                                       // Keep the source tree free of __pycache__ folders.
                                       "PYTHONDONTWRITEBYTECODE=1"};
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string entry = *e;
    if (entry.starts_with("PYTHONPATH=")) {
      python_path += ":" + entry.substr(11);
    } else if (!entry.starts_with("MPLBACKEND=") && !entry.starts_with("PYTHONHOME=")) {
      // PYTHONHOME of another interpreter (pyenv) would break /usr/bin/python3.
      env_storage.push_back(entry);
    }
  }
  env_storage.push_back(python_path);

  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<char*> envp;
  for (std::string& e : env_storage) envp.push_back(e.data());
  envp.push_back(nullptr);

  pid_t pid = 0;
  if (const int rc = posix_spawn(&pid, kPython, nullptr, nullptr, argv.data(), envp.data());
      rc != 0) {
    throw Error(ErrorKind::io, std::string("cannot start python: ") + std::strerror(rc),
                {.file = kPython});
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw Error(ErrorKind::internal, "lost the python process");
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return 128 + WTERMSIG(status);
}

const Registrar registrar{FreeCommand{
    .name = "plot",
    .description = "render the PNG figures of a results folder (into DIR/figures)",
    .setup =
        [](CLI::App& sub, int& exit_code) {
          struct Options {
            std::string results_dir;
            std::string figures_dir;
          };
          auto options = std::make_shared<Options>();
          sub.add_option("dir", options->results_dir, "results folder (holds run.json)")
              ->required();
          sub.add_option("--out", options->figures_dir, "folder for the PNGs (default DIR/figures)")
              ->type_name("FIGDIR");
          sub.callback([options, &exit_code] {
            try {
              exit_code = run_plot(options->results_dir, options->figures_dir);
            } catch (...) {
              exit_code = report_current_exception(std::cerr);
            }
          });
        },
}};

}  // namespace
}  // namespace liquefy::app
