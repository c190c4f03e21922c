// liquefy.lab(...) and liquefy.sweep(...): element tests from a dict or a case file through
// the lab's own reader, results as numpy arrays, sweeps on the lab's thread pool.
#include <fmt/format.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <optional>

#include "core/cancel.hpp"
#include "core/error.hpp"
#include "io/case_file.hpp"
#include "io/check.hpp"
#include "io/csv.hpp"
#include "io/run_manifest.hpp"
#include "lab/case.hpp"
#include "lab/output.hpp"
#include "lab/sweep.hpp"
#include "python/bindings.hpp"
#include "python/convert.hpp"

namespace liquefy::python {
namespace {

namespace fs = std::filesystem;

/// The case as the lab reads it: a file (with `overrides` applied) or the TOML text of a dict.
io::CaseFile load_case(const std::string& source, bool is_file,
                       const std::vector<std::string>& overrides) {
  return is_file ? io::CaseFile::load(source, overrides)
                 : io::CaseFile::parse(source, kDictCase, overrides);
}

/// Reads the lab case and checks the whole file: the runner's own tables ([reduced],
/// [[check]], `command`) are accepted here as the CLI accepts them.
lab::LabCase read_case(io::CaseFile& file) {
  io::TableReader root = file.root();
  const std::string command = root.string("command", "lab");
  if (command != "lab") {
    throw input_error(
        fmt::format("this case is for `liquefy {}`; run it with liquefy.run()", command),
        root.context("command"));
  }
  if (auto reduced = root.optional_table("reduced")) reduced->accept_all();
  (void)io::read_checks(root);
  lab::LabCase lab_case = lab::read_lab_case(root);
  root.finish();
  return lab_case;
}

/// Rows as an (N, columns) float64 array that owns the vector's memory (no copy).
py::array_t<double> rows_array(std::vector<double>&& values, std::size_t columns) {
  auto* owned = new std::vector<double>(std::move(values));
  py::capsule release(owned, [](void* p) { delete static_cast<std::vector<double>*>(p); });
  const auto rows = static_cast<py::ssize_t>(owned->size() / columns);
  return py::array_t<double>({rows, static_cast<py::ssize_t>(columns)},
                             {static_cast<py::ssize_t>(columns * sizeof(double)),
                              static_cast<py::ssize_t>(sizeof(double))},
                             owned->data(), release);
}

/// Calls a Python progress callable with the fraction done, at most every 0.2 s.
class ProgressRelay {
 public:
  explicit ProgressRelay(py::object callback) : callback_(std::move(callback)) {}
  bool active() const { return !callback_.is_none(); }
  void operator()(double fraction, bool force = false) {
    const auto now = std::chrono::steady_clock::now();
    if (!force && now - last_ < std::chrono::milliseconds(200)) return;
    last_ = now;
    py::gil_scoped_acquire gil;
    try {
      callback_(fraction);
    } catch (py::error_already_set&) {
      // A broken progress display must not end the run; the run's result is what counts.
    }
  }

 private:
  py::object callback_;
  std::chrono::steady_clock::time_point last_{};
};

void write_manifest(const fs::path& dir, const io::CaseFile& file, const std::string& source,
                    bool is_file, const std::vector<std::string>& overrides,
                    const std::string& result_type, io::RunStatus status, const std::string& error,
                    const std::string& summary, std::chrono::system_clock::time_point start) {
  io::RunManifest manifest;
  manifest.command = "lab";
  manifest.result_type = result_type;
  manifest.case_file = is_file ? fs::absolute(source).lexically_normal().string() : kDictCase;
  manifest.case_name = is_file ? file.name() : "python";
  manifest.resolved_case_json = file.resolved_json();
  manifest.overrides = overrides;
  manifest.extra_json = summary;
  manifest.status = status;
  manifest.error_message = error;
  manifest.start_time = start;
  manifest.end_time = std::chrono::system_clock::now();
  manifest.write(dir);
}

py::dict run_single(io::CaseFile& file, const lab::LabCase& lab_case, const std::string& source,
                    bool is_file, const std::vector<std::string>& overrides,
                    const std::optional<std::string>& out, const py::object& progress) {
  const auto start = std::chrono::system_clock::now();
  const std::string result_type = lab_case.iso_error ? "lab_iso_error" : "lab";
  const std::size_t columns = lab::results_columns().size();
  std::vector<double> rows;
  lab::StepDecimator decimator(lab_case, [&rows](const lab::StepRecord& r) {
    const std::vector<double> row = lab::results_row(r);
    rows.insert(rows.end(), row.begin(), row.end());
  });
  ProgressRelay relay(progress);
  lab::RunHooks hooks;
  hooks.on_step = [&decimator](const lab::StepRecord& r) { decimator.record(r); };
  hooks.cancelled = [] { return cancel::requested(); };
  if (relay.active()) hooks.on_progress = [&relay](double f) { relay(f); };

  std::optional<fs::path> dir;
  if (out) {
    dir = fs::path(*out);
    fs::create_directories(*dir);
    io::write_file_atomically(*dir / "case.toml", file.toml_text());
    write_manifest(*dir, file, source, is_file, overrides, result_type, io::RunStatus::running, "",
                   "{}", start);
  }
  InterruptScope interrupt;
  lab::RunOutput output;
  std::string error;
  try {
    py::gil_scoped_release release;
    output = dir ? lab::run_case(lab_case, *dir, hooks) : lab::run_case_in_memory(lab_case, hooks);
  } catch (const std::exception& e) {
    error = e.what();
    if (dir) {
      write_manifest(*dir, file, source, is_file, overrides, result_type, io::RunStatus::failed,
                     error, "{}", start);
    }
    throw;
  }
  decimator.close();
  const bool interrupted = interrupt.interrupted() || output.result.cancelled;
  if (relay.active()) relay(1.0, true);
  if (dir) {
    nlohmann::json summary;
    summary["model"] = lab_case.model_label;
    summary["steps"] = output.result.steps;
    summary["results"] = "results.csv";
    summary["metrics"] = "metrics.json";
    summary["warnings"] = lab_case.warnings;
    write_manifest(*dir, file, source, is_file, overrides, result_type,
                   interrupted ? io::RunStatus::interrupted : io::RunStatus::ok,
                   interrupted ? "interrupted (KeyboardInterrupt)" : "", summary.dump(), start);
  }
  py::dict result;
  result["kind"] = "lab";
  result["columns"] = lab::results_columns();
  result["data"] = rows_array(std::move(rows), columns);
  result["metrics"] = from_json(output.metrics_json);
  result["quantities"] = output.quantities;
  result["model"] = lab_case.model_label;
  result["warnings"] = lab_case.warnings;
  result["case"] = from_json(file.resolved_json());
  result["out"] = dir ? py::cast(dir->string()) : py::none();
  result["interrupted"] = interrupted;
  return result;
}

py::dict run_many(io::CaseFile& file, std::vector<lab::SweepAxis> axes, const std::string& source,
                  bool is_file, const std::vector<std::string>& overrides, const std::string& out,
                  unsigned threads, bool quiet) {
  const auto start = std::chrono::system_clock::now();
  const fs::path dir(out);
  fs::create_directories(dir);
  io::write_file_atomically(dir / "case.toml", file.toml_text());
  write_manifest(dir, file, source, is_file, overrides, "lab_sweep", io::RunStatus::running, "",
                 "{}", start);
  lab::SweepOptions options;
  options.threads = threads;
  options.quiet = quiet;
  InterruptScope interrupt;
  std::vector<lab::SweepMember> members;
  try {
    py::gil_scoped_release release;
    members = lab::run_sweep(file, axes, dir, options);
  } catch (const std::exception& e) {
    write_manifest(dir, file, source, is_file, overrides, "lab_sweep", io::RunStatus::failed,
                   e.what(), "{}", start);
    throw;
  }
  const bool interrupted = interrupt.interrupted();
  nlohmann::json summary;
  summary["members"] = nlohmann::json::array();
  py::list list;
  std::string failures;
  for (const auto& member : members) {
    const char* status = member.status();
    summary["members"].push_back({{"folder", member.folder},
                                  {"overrides", member.overrides},
                                  {"model", member.model_label},
                                  {"status", status},
                                  {"error", member.error}});
    if (!member.error.empty()) failures += fmt::format("\n  {}: {}", member.folder, member.error);
    py::dict entry;
    entry["folder"] = (dir / member.folder).string();
    entry["overrides"] = member.overrides;
    entry["model"] = member.model_label;
    entry["quantities"] = member.quantities;
    entry["status"] = status;
    entry["error"] = member.error;
    list.append(entry);
  }
  summary["sweep"] = "sweep.csv";
  write_manifest(dir, file, source, is_file, overrides, "lab_sweep",
                 interrupted        ? io::RunStatus::interrupted
                 : failures.empty() ? io::RunStatus::ok
                                    : io::RunStatus::failed,
                 interrupted        ? "interrupted (KeyboardInterrupt)"
                 : failures.empty() ? ""
                                    : "sweep members failed:" + failures,
                 summary.dump(), start);
  py::dict result;
  result["kind"] = "sweep";
  result["out"] = dir.string();
  result["members"] = list;
  py::list keys;
  for (const auto& axis : axes) keys.append(axis.key);
  result["axes"] = keys;
  result["interrupted"] = interrupted;
  result["failures"] = failures;
  return result;
}

}  // namespace

void bind_lab(py::module_& m) {
  m.def(
      "case_text", [](const py::handle& mapping) { return toml_text(mapping); },
      "The TOML text of a case given as a dict (what the case-file readers see).");
  m.def("toml_literal",
        [](const py::handle& value, const std::string& key) { return toml_literal(value, key); });
  m.def(
      "lab",
      [](const std::string& source, bool is_file, const std::vector<std::string>& overrides,
         const std::vector<std::pair<std::string, std::vector<std::string>>>& extra_axes,
         const std::optional<std::string>& out, const py::object& progress, unsigned threads,
         bool quiet) -> py::dict {
        io::CaseFile file = load_case(source, is_file, overrides);
        // Every member is read (and validated) by run_sweep; the base is read here so a bad
        // case fails before anything is written.
        const lab::LabCase lab_case = read_case(file);
        std::vector<lab::SweepAxis> axes = lab::read_sweep(file);
        for (const auto& [key, values] : extra_axes) axes.push_back({key, values});
        if (axes.empty())
          return run_single(file, lab_case, source, is_file, overrides, out, progress);
        if (!out)
          throw input_error("a sweep writes its members' folders: give out=", {.key = "out"});
        return run_many(file, std::move(axes), source, is_file, overrides, *out, threads, quiet);
      },
      py::arg("source"), py::arg("is_file"), py::arg("overrides"), py::arg("axes"), py::arg("out"),
      py::arg("progress"), py::arg("threads"), py::arg("quiet"));
}

}  // namespace liquefy::python
