#include "app/runner.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <ctime>
#include <fstream>
#include <iterator>
#include <new>
#include <ostream>
#include <sstream>
#include <system_error>

#include "core/cancel.hpp"
#include "core/error.hpp"
#include "io/case_file.hpp"
#include "io/check.hpp"
#include "io/csv.hpp"

namespace liquefy::app {
namespace fs = std::filesystem;

namespace {

Error output_error(const fs::path& dir, const std::string& message,
                   const std::string& allowed = {}) {
  return input_error(message,
                     ErrorContext{.key = "--out", .value = dir.string(), .allowed = allowed});
}

/// The whole content of a file, or nothing when it cannot be read.
std::optional<std::string> file_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/// Whether `dir` holds anything (hidden files included).
bool has_entries(const fs::path& dir) {
  std::error_code ec;
  return fs::directory_iterator(dir, ec) != fs::directory_iterator();
}

/// The output folder of one run and how it came to be: created by this run (the folders
/// `created`, outermost first) or found existing (empty, or emptied under --force). An
/// input error then takes everything away again, so bad input never leaves a folder.
struct OutputFolder {
  fs::path dir;
  std::vector<fs::path> created;
  /// Everything inside `dir` is this run's: it was created, found empty or emptied.
  bool owns_contents = false;

  /// Removes what this run put there: the folder it created (or the contents of a folder
  /// that existed before and held nothing else), then the parents it created, innermost
  /// first and only while they are empty: another run started at the same moment may
  /// have put its own folder next to this one (two runs into `runs/` of a fresh checkout).
  void discard() {
    std::error_code ec;
    if (!created.empty()) {
      fs::remove_all(created.back(), ec);
      for (auto parent = std::next(created.rbegin()); parent != created.rend(); ++parent) {
        if (!fs::is_empty(*parent, ec) || ec) break;
        fs::remove(*parent, ec);
      }
    } else if (owns_contents && fs::is_directory(dir, ec)) {
      for (const auto& entry : fs::directory_iterator(dir, ec)) fs::remove_all(entry.path(), ec);
    }
    created.clear();
    owns_contents = false;
  }

  /// Whether the folder holds nothing but what the runner itself writes before the
  /// command starts: then an input error the command finds on reading its case can take
  /// the folder away; anything the command wrote (a checkpoint) must stay.
  [[nodiscard]] bool holds_only_the_manifest() const {
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
      const std::string name = entry.path().filename().string();
      if (name != "run.json" && name != "case.toml") return false;
    }
    return !ec;
  }

  /// Under --force: the earlier run's files go, now that the new case has been read.
  void empty() {
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(dir, ec)) fs::remove_all(entry.path(), ec);
    if (ec)
      throw output_error(dir, fmt::format("cannot empty the output folder: {}", ec.message()));
    if (has_entries(dir)) throw output_error(dir, "cannot empty the output folder");
    owns_contents = true;
  }
};

/// Creates `dir` (and parents) and proves it writable with a probe file. Input error naming
/// the offending path when a parent is a regular file, creation is refused, writing fails,
/// or the folder already holds files (another run's, which must not mix with this one's)
/// and `force` is not given. Under `force` only a folder that is a liquefy run (has
/// run.json) is emptied, and only later (empty_if_forced), once the case has been read.
/// The command of the earlier run whose run.json is in `dir` ("" when none can be read).
std::string earlier_run_command(const fs::path& dir) {
  std::ifstream in(dir / "run.json");
  if (!in) return {};
  const nlohmann::json manifest = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (!manifest.is_object() || !manifest.contains("command") || !manifest["command"].is_string()) {
    return {};
  }
  return manifest["command"].get<std::string>();
}

OutputFolder prepare_output_dir(const fs::path& dir, bool force,
                                const std::string& resuming_command) {
  std::error_code ec;
  OutputFolder folder{.dir = dir};
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) {
    throw output_error(dir, "the output folder exists and is not a folder");
  }
  if (fs::is_directory(dir, ec)) {
    folder.owns_contents = !has_entries(dir);
    // A command that continues its own earlier run in place (calibrate: evaluations.csv) keeps
    // the folder of an earlier run of the same command; --force still starts it over.
    const bool resumes = !folder.owns_contents && !force && !resuming_command.empty() &&
                         earlier_run_command(dir) == resuming_command;
    if (!folder.owns_contents && !resumes) {
      if (!force) {
        throw output_error(
            dir,
            fs::exists(dir / "run.json", ec) ? "the output folder holds another run's results"
                                             : "the output folder is not empty",
            "a new or empty folder, or --force to empty a folder that holds an earlier run");
      }
      // Only a folder whose run.json is a liquefy manifest: a stray run.json in a folder
      // of one's own must not get it emptied.
      if (earlier_run_command(dir).empty()) {
        throw output_error(dir,
                           "the output folder is not empty and holds no run.json of a liquefy "
                           "run: --force empties only folders of earlier liquefy runs",
                           "a new or empty folder");
      }
    }
  }
  std::vector<fs::path> missing;
  for (fs::path p = fs::absolute(dir); !p.empty(); p = p.parent_path()) {
    if (fs::exists(p, ec)) {
      if (!fs::is_directory(p, ec)) {
        throw output_error(dir, fmt::format("cannot create the output folder: '{}' is a file, "
                                            "not a folder",
                                            p.string()));
      }
      break;
    }
    missing.push_back(p);
    if (p == p.parent_path()) break;
  }
  for (auto it = missing.rbegin(); it != missing.rend(); ++it) {
    if (!fs::create_directory(*it, ec) && ec) {
      folder.discard();
      throw output_error(dir, fmt::format("cannot create the output folder: {}", ec.message()));
    }
    folder.created.push_back(*it);
  }
  const fs::path probe = dir / fmt::format(".liquefy-write-test-{}", ::getpid());
  bool writable = false;
  {
    std::ofstream file(probe);
    file << "probe\n";
    file.flush();
    writable = file.good();
  }
  fs::remove(probe, ec);
  if (!writable) {
    folder.discard();
    throw output_error(dir, "the output folder is not writable");
  }
  return folder;
}

/// `[reduced] set = ["key=value", ...]` read straight from the TOML text: the validating
/// reader has no string-array accessor, and these strings are overrides, not case values.
std::vector<std::string> read_reduced_overrides(const io::CaseFile& case_file) {
  toml::table table;
  try {
    table = toml::parse(case_file.toml_text(), case_file.file().string());
  } catch (const toml::parse_error& e) {
    throw input_error(std::string(e.description()),
                      ErrorContext{.file = case_file.file().string()});
  }
  std::vector<std::string> overrides;
  const toml::node_view set = table["reduced"]["set"];
  if (!set) return overrides;
  const toml::array* array = set.as_array();
  if (array == nullptr) {
    throw input_error("must be an array of \"key=value\" strings",
                      ErrorContext{.file = case_file.file().string(), .key = "reduced.set"});
  }
  for (std::size_t index = 0; index < array->size(); ++index) {
    const toml::node& item = *array->get(index);
    const auto text = item.value<std::string>();
    if (!text || text->find('=') == std::string::npos) {
      throw input_error("every entry must be a \"key=value\" string",
                        ErrorContext{.file = case_file.file().string(),
                                     .line = static_cast<int>(item.source().begin.line),
                                     .column = static_cast<int>(item.source().begin.column),
                                     .key = "reduced.set",
                                     .value = fmt::format("entry {}", index)});
    }
    overrides.push_back(*text);
  }
  return overrides;
}

double seconds_between(std::chrono::system_clock::time_point a,
                       std::chrono::system_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

/// Adds the check verdict to the handler's summary so run.json alone tells the whole story.
std::string summary_with_checks(const std::string& extra_json, const CaseRunOutcome& outcome) {
  nlohmann::json summary = nlohmann::json::object();
  if (!extra_json.empty()) {
    summary = nlohmann::json::parse(extra_json, nullptr, /*allow_exceptions=*/false);
    if (summary.is_discarded() || !summary.is_object()) {
      throw Error(ErrorKind::internal, "the command's summary (extra_json) is not a JSON object");
    }
  }
  summary["checks"] = {{"passed", outcome.checks_passed},
                       {"failed", outcome.checks_failed},
                       {"skipped", outcome.checks_skipped}};
  return summary.dump();
}

}  // namespace

std::string timestamp_for_path(std::chrono::system_clock::time_point when) {
  const std::time_t t = std::chrono::system_clock::to_time_t(when);
  std::tm utc{};
  gmtime_r(&t, &utc);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y%m%d-%H%M%S", &utc);
  return buffer;
}

fs::path default_out_dir(const std::string& case_name, std::chrono::system_clock::time_point when) {
  const fs::path base =
      fs::path("runs") / fmt::format("{}-{}", case_name, timestamp_for_path(when));
  fs::path candidate = base;
  for (int n = 2; fs::exists(candidate); ++n) candidate = fmt::format("{}-{}", base.string(), n);
  return candidate;
}

const CaseCommand* find_case_command(const std::string& name) {
  for (const CaseCommand& c : case_commands()) {
    if (c.name == name) return &c;
  }
  return nullptr;
}

const CaseCommand& command_for_case_file(const fs::path& case_file) {
  std::vector<std::string> names;
  for (const CaseCommand& c : case_commands()) names.push_back(c.name);
  const std::string known = names.empty() ? "none" : fmt::format("{}", fmt::join(names, ", "));

  toml::table table;
  try {
    table = toml::parse_file(case_file.string());
  } catch (const toml::parse_error& e) {
    throw input_error(std::string(e.description()),
                      ErrorContext{.file = case_file.string(),
                                   .line = static_cast<int>(e.source().begin.line),
                                   .column = static_cast<int>(e.source().begin.column)});
  }
  std::string name;
  ErrorContext context{.file = case_file.string()};
  if (const toml::node* node = table.get("command")) {
    const auto value = node->value<std::string>();
    context.line = static_cast<int>(node->source().begin.line);
    context.column = static_cast<int>(node->source().begin.column);
    context.key = "command";
    if (!value) throw input_error("must be a string naming a command", context);
    name = *value;
    context.value = '"' + name + '"';
  } else {
    name = fs::absolute(case_file).parent_path().filename().string();
    context.allowed = known;
    if (find_case_command(name) == nullptr) {
      throw input_error(fmt::format("no case command '{}' (named by the case's folder) and no "
                                    "top-level `command = \"...\"` key",
                                    name),
                        context);
    }
  }
  const CaseCommand* command = find_case_command(name);
  if (command == nullptr) {
    context.allowed = known;
    const std::string hint = io::closest_match(name, names);
    throw input_error(
        hint.empty() ? "unknown command" : fmt::format("unknown command; did you mean '{}'?", hint),
        context);
  }
  return *command;
}

namespace {
/// One line per check, then the totals, as printed after a run.
void print_checks(std::ostream& out, const std::vector<io::CheckOutcome>& outcomes) {
  for (const io::CheckOutcome& c : outcomes) {
    out << fmt::format("  {} {}: {}\n", c.skipped ? "skip" : (c.passed ? "pass" : "FAIL"), c.name,
                       c.detail);
  }
  const int passed = io::count_passed(outcomes);
  const int failed = io::count_failed(outcomes);
  const int skipped = static_cast<int>(outcomes.size()) - passed - failed;
  out << fmt::format("checks: {} passed, {} failed", passed, failed)
      << (skipped > 0 ? fmt::format(", {} skipped (full size only)", skipped) : "") << '\n';
}
}  // namespace

int report_current_exception(std::ostream& err, std::string* message,
                             const io::CaseFile* case_file) {
  std::string text;
  int code = kExitFailure;
  try {
    throw;
  } catch (const Error& e) {
    text = e.what();
    code = exit_code(e.kind());
    // A misspelt key often shows up first as some other complaint ("needs an ending rule"
    // for `csrr`): the typo is the error to fix, so it is the one reported.
    if (e.kind() == ErrorKind::input && case_file != nullptr) {
      if (const auto typo = case_file->likely_typo()) text = typo->what();
    }
  } catch (const std::bad_alloc&) {
    text = "out of memory";
  } catch (const std::exception& e) {
    text = fmt::format("internal error: {}", e.what());
  } catch (...) {
    text = "internal error: an exception that is not a std::exception";
  }
  err << "error: " << text << '\n';
  if (message != nullptr) *message = text;
  return code;
}

std::vector<std::string> reduced_overrides(const io::CaseFile& case_file) {
  return read_reduced_overrides(case_file);
}

std::vector<io::CheckSpec> read_whole_case(const CaseCommand& command, io::CaseFile& case_file) {
  io::TableReader root = case_file.root();
  const std::string declared = root.string("command", command.name);
  if (declared != command.name) {
    throw input_error(
        fmt::format("this case is for `liquefy {}`, not `liquefy {}`", declared, command.name),
        root.context("command"));
  }
  if (auto reduced = root.optional_table("reduced")) reduced->accept_all();
  std::vector<io::CheckSpec> checks = io::read_checks(root);
  if (command.read_case) {
    if (const auto names = command.read_case(case_file)) io::check_quantities_exist(checks, *names);
  }
  return checks;
}

CaseRunOutcome run_case(const CaseCommand& command, const CaseRunRequest& request,
                        std::ostream& out, std::ostream& err) {
  CaseRunOutcome outcome;
  const auto start = std::chrono::system_clock::now();
  auto reject = [&](const io::CaseFile* file, OutputFolder* folder) {
    outcome.exit_code = report_current_exception(err, &outcome.error_message, file);
    outcome.status = io::RunStatus::failed;
    if (folder != nullptr) folder->discard();
    outcome.out_dir.clear();  // no run took place, so there is no results folder to point at
    outcome.wall_seconds = seconds_between(start, std::chrono::system_clock::now());
    return outcome;
  };

  // From the first moment: a Ctrl-C while the case is read or run.json is first written
  // must not kill the process between creating the folder and finalising it. The command
  // sees the request at its first poll and finalises an interrupted run.
  cancel::install_signal_handler();

  // Phase 1: read and validate everything; nothing may be left behind when the case or the
  // output folder is unusable.
  std::optional<io::CaseFile> case_file;
  std::vector<std::string> overrides;
  std::vector<io::CheckSpec> checks;
  OutputFolder folder;
  std::vector<std::string> warnings;
  try {
    std::error_code ec;
    if (!fs::is_regular_file(request.case_file, ec)) {
      throw input_error(fs::exists(request.case_file, ec) ? "the case file is not a regular file"
                                                          : "the case file does not exist",
                        ErrorContext{.file = request.case_file.string()});
    }
    const std::string case_name = request.case_file.stem().string();
    outcome.out_dir = request.out_dir.empty() ? default_out_dir(case_name, start) : request.out_dir;
    folder = prepare_output_dir(outcome.out_dir, request.force,
                                command.resumes_in_out_dir ? command.name : std::string());

    case_file.emplace(io::CaseFile::load(request.case_file, request.overrides));
    if (request.reduced) {
      overrides = read_reduced_overrides(*case_file);
      if (!overrides.empty()) {
        overrides.insert(overrides.end(), request.overrides.begin(), request.overrides.end());
        case_file.emplace(io::CaseFile::load(request.case_file, overrides));
      }
    }
    if (overrides.empty()) overrides = request.overrides;
    case_file->on_warning([&err, &warnings, quiet = request.quiet](const std::string& text) {
      warnings.push_back(text);
      if (!quiet) err << "warning: " << text << '\n';
    });

    checks = read_whole_case(command, *case_file);
    // --force: the earlier run goes now (a resumable command's own earlier run otherwise stays)
    if (!folder.owns_contents && request.force) folder.empty();
  } catch (...) {
    return reject(case_file ? &*case_file : nullptr, &folder);
  }

  // Phase 2: the run exists; from here on run.json records how it ended.
  io::RunManifest manifest;
  manifest.command = command.name;
  manifest.result_type = command.result_type.empty() ? command.name : command.result_type;
  manifest.case_file = fs::absolute(request.case_file).lexically_normal().string();
  manifest.case_name = case_file->name();
  manifest.overrides = overrides;
  manifest.start_time = start;
  RunContext context{.case_file = *case_file,
                     .out_dir = outcome.out_dir,
                     .quiet = request.quiet,
                     .manifest = manifest,
                     .quantities = {}};
  bool handler_finished = false;
  // A command continuing its own earlier run in this folder (calibrate) may still refuse
  // to (another case's evaluations): the earlier run's record then goes back as it was.
  const bool resuming = folder.created.empty() && !folder.owns_contents;
  std::optional<std::pair<std::string, std::optional<std::string>>> earlier_record;
  if (resuming) {
    if (auto manifest_text = file_text(outcome.out_dir / "run.json")) {
      earlier_record.emplace(std::move(*manifest_text), file_text(outcome.out_dir / "case.toml"));
    }
  }
  try {
    manifest.resolved_case_json = case_file->resolved_json();
    manifest.warnings = warnings;
    manifest.write(outcome.out_dir);
    io::write_file_atomically(outcome.out_dir / "case.toml", case_file->toml_text());
    command.run(context);
    handler_finished = true;
  } catch (const Error& e) {
    // A command without read_case reads its case in the handler: bad input found there is
    // bad input like any other and leaves no folder. With read_case the case was read in
    // full already, so an input error now is one the computation met (a CSR the material
    // cannot reach): its partial results stay, with run.json "failed".
    // That holds only while the folder has nothing of the command's yet: a stage set up
    // late (a continuum base whose V_p ≤ V_s) must not take the earlier stages' results
    // and checkpoint with it.
    if (e.kind() == ErrorKind::input && !cancel::requested()) {
      if (earlier_record) {
        io::write_file_atomically(outcome.out_dir / "run.json", earlier_record->first);
        std::error_code ec;
        if (earlier_record->second) {
          io::write_file_atomically(outcome.out_dir / "case.toml", *earlier_record->second);
        } else {
          fs::remove(outcome.out_dir / "case.toml", ec);
        }
        return reject(&*case_file, nullptr);
      }
      if (!command.read_case && folder.holds_only_the_manifest()) {
        return reject(&*case_file, &folder);
      }
    }
    outcome.exit_code = report_current_exception(err, &outcome.error_message, &*case_file);
  } catch (...) {
    outcome.exit_code = report_current_exception(err, &outcome.error_message, &*case_file);
  }

  if (cancel::requested()) {
    outcome.status = io::RunStatus::interrupted;
    if (handler_finished) {
      outcome.exit_code = kExitInterrupted;
      outcome.error_message = "interrupted by a signal (Ctrl-C)";
    } else {
      outcome.exit_code = kExitAbandoned;
      outcome.error_message =
          "interrupted, and the output could not be finalised: " + outcome.error_message;
    }
  } else if (!handler_finished) {
    outcome.status = io::RunStatus::failed;
  } else {
    outcome.status = io::RunStatus::ok;
    try {
      const std::vector<io::CheckOutcome> results =
          io::evaluate(checks, context.quantities, outcome.out_dir, request.reduced);
      io::write_file_atomically(outcome.out_dir / "checks.json", io::checks_json(results));
      outcome.checks_passed = io::count_passed(results);
      outcome.checks_failed = io::count_failed(results);
      outcome.checks_skipped =
          static_cast<int>(results.size()) - outcome.checks_passed - outcome.checks_failed;
      manifest.extra_json = summary_with_checks(manifest.extra_json, outcome);
      if (!results.empty() && !request.quiet) print_checks(out, results);
      for (const io::CheckOutcome& c : results) {
        if (!c.passed && !c.skipped) err << "check failed: " << c.name << ": " << c.detail << '\n';
      }
      if (outcome.checks_failed > 0) {
        outcome.exit_code = kExitChecksFailed;
        outcome.error_message =
            fmt::format("{} of {} checks failed", outcome.checks_failed, results.size());
      }
    } catch (...) {
      outcome.exit_code = report_current_exception(err, &outcome.error_message);
      outcome.status = io::RunStatus::failed;
    }
  }

  manifest.status = outcome.status;
  manifest.error_message = outcome.error_message;
  manifest.end_time = std::chrono::system_clock::now();
  manifest.warnings = warnings;
  manifest.warnings.insert(manifest.warnings.end(), context.warnings.begin(),
                           context.warnings.end());
  outcome.wall_seconds = seconds_between(start, manifest.end_time);
  try {
    const cancel::Finalising finalising;
    manifest.resolved_case_json = case_file->resolved_json();
    manifest.write(outcome.out_dir);
  } catch (...) {
    const int code = report_current_exception(err, &outcome.error_message);
    if (outcome.exit_code == kExitOk) outcome.exit_code = code;
    if (outcome.exit_code == kExitInterrupted) outcome.exit_code = kExitAbandoned;
  }
  if (!request.quiet) {
    const std::size_t n = manifest.warnings.size();
    out << fmt::format("{}: {} in {:.2f} s{}, results in {}{}\n", command.name,
                       io::to_string(outcome.status), outcome.wall_seconds,
                       n == 0 ? "" : fmt::format(", {} warning{} (run.json)", n, n == 1 ? "" : "s"),
                       outcome.out_dir.string(),
                       context.headline.empty() ? "" : " — " + context.headline);
  }
  return outcome;
}

std::vector<fs::path> expand_case_paths(const fs::path& path) {
  std::error_code ec;
  if (fs::is_regular_file(path, ec)) return {path};
  if (!fs::is_directory(path, ec)) {
    throw input_error("no such case file or folder", ErrorContext{.file = path.string()});
  }
  std::vector<fs::path> files;
  for (const auto& entry : fs::recursive_directory_iterator(path)) {
    if (entry.is_regular_file() && entry.path().extension() == ".toml")
      files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

namespace {
std::string display_path(const fs::path& p) {
  std::error_code ec;
  const fs::path relative = fs::relative(p, fs::current_path(), ec);
  return !ec && !relative.empty() && *relative.begin() != ".." ? relative.string() : p.string();
}

/// Indents captured stderr under a FAIL line.
std::string indented(const std::string& text) {
  std::string result;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) result += "    " + line + "\n";
  return result;
}
}  // namespace

VerifyResult verify_cases(const VerifyRequest& request, std::ostream& out, std::ostream& err) {
  VerifyResult result;
  for (const fs::path& file : request.cases) {
    const std::string shown = display_path(file);
    std::ostringstream run_out;
    std::ostringstream run_err;
    CaseRunOutcome outcome;
    std::string command_name = "?";
    try {
      const CaseCommand& command = command_for_case_file(file);
      command_name = command.name;
      const fs::path member =
          request.out_root / fmt::format("{}-{}",
                                         fs::absolute(file).parent_path().filename().string(),
                                         file.stem().string());
      // A folder left by an earlier verify must not lend its files to this run.
      std::error_code ec;
      if (fs::exists(member / "run.json", ec)) fs::remove_all(member, ec);
      CaseRunRequest run{.case_file = file,
                         .overrides = {},
                         .out_dir = member,
                         .quiet = request.quiet,
                         .reduced = request.reduced};
      outcome = run_case(command, run, run_out, run_err);
    } catch (...) {
      outcome.exit_code = report_current_exception(run_err, &outcome.error_message);
      outcome.status = io::RunStatus::failed;
    }
    const bool passed = outcome.exit_code == kExitOk;
    (passed ? result.passed : result.failed) += 1;
    const std::string checks = fmt::format(
        "checks {} passed, {} failed{}", outcome.checks_passed, outcome.checks_failed,
        outcome.checks_skipped > 0 ? fmt::format(", {} skipped", outcome.checks_skipped) : "");
    if (passed) {
      if (!request.quiet) {
        out << fmt::format("PASS  {}  [{}]  {:.2f} s  {}\n", shown, command_name,
                           outcome.wall_seconds, checks);
      }
    } else {
      out << fmt::format("FAIL  {}  [{}]  {:.2f} s  {}  (exit {}{})\n", shown, command_name,
                         outcome.wall_seconds, checks, outcome.exit_code,
                         outcome.out_dir.empty() ? "" : ", results in " + outcome.out_dir.string());
      err << indented(run_err.str());
    }
    out.flush();
    if (outcome.exit_code == kExitInterrupted || cancel::requested()) {
      result.interrupted = true;
      break;
    }
  }
  out << fmt::format("{} passed, {} failed\n", result.passed, result.failed);
  result.exit_code = result.interrupted  ? kExitInterrupted
                     : result.failed > 0 ? kExitFailure
                                         : kExitOk;
  return result;
}

bool quiet_requested(const CLI::App& sub) {
  for (const CLI::App* app = &sub; app != nullptr; app = app->get_parent()) {
    for (const CLI::Option* option : app->get_options()) {
      if (option->check_lname("quiet") && option->count() > 0) return true;
    }
  }
  return false;
}

CLI::App* add_case_subcommand(CLI::App& app, const CaseCommand& command, int& exit_code) {
  struct Options {
    std::string case_file;
    std::vector<std::string> overrides;
    std::string out_dir;
    bool reduced = false;
    bool force = false;
  };
  auto options = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(command.name, command.description);
  sub->add_option("case", options->case_file, "case file (TOML)")->required();
  sub->add_option("--set", options->overrides,
                  command.example_override.empty()
                      ? std::string("override a case key (repeatable)")
                      : fmt::format("override a case key, e.g. --set {} (repeatable)",
                                    command.example_override))
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
  sub->add_option("--out", options->out_dir, "output folder (default runs/<case>-<timestamp>)")
      ->type_name("DIR");
  sub->add_flag("--force", options->force,
                "reuse an --out folder that holds an earlier run (emptied first)");
  sub->add_flag("--reduced", options->reduced, "apply the case's [reduced] overrides (CI size)");
  sub->add_flag("--quiet,-q")->description("no progress or summary on stdout");
  sub->callback([sub, options, &command, &exit_code] {
    CaseRunRequest request{.case_file = options->case_file,
                           .overrides = options->overrides,
                           .out_dir = options->out_dir,
                           .quiet = quiet_requested(*sub),
                           .reduced = options->reduced,
                           .force = options->force};
    exit_code = run_case(command, request, std::cout, std::cerr).exit_code;
  });
  return sub;
}

}  // namespace liquefy::app
