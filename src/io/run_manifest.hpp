#pragma once
// run.json: what ran, with which inputs, how it ended. Written at start (status "running")
// and rewritten atomically at the end with ok | failed | interrupted.

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

namespace liquefy::io {

enum class RunStatus { running, ok, failed, interrupted };

struct RunManifest {
  std::string command;  ///< "lab", "dem", "continuum", ...
  std::string
      result_type;  ///< what `liquefy plot` uses to pick figures ("lab", "lab_sweep", "dem", ...)
  std::string case_file;
  std::string case_name;
  std::string resolved_case_json = "{}";  ///< from CaseFile::resolved_json()
  std::vector<std::string> overrides;
  std::string extra_json = "{}";  ///< module-specific summary, merged under "summary"
  RunStatus status = RunStatus::running;
  std::string error_message;
  /// Legal but suspicious inputs (io::TableReader::warn) and the handler's own warnings.
  std::vector<std::string> warnings;
  std::chrono::system_clock::time_point start_time = std::chrono::system_clock::now();
  std::chrono::system_clock::time_point end_time{};

  /// JSON text with tool version and git hash, times (ISO 8601 UTC), wall time in seconds.
  std::string to_json() const;
  void write(const std::filesystem::path& directory) const;  ///< atomically, as run.json
};

const char* to_string(RunStatus status);

}  // namespace liquefy::io
