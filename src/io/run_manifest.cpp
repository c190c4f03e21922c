#include "io/run_manifest.hpp"

#include <fmt/format.h>

#include <cstdlib>
#include <ctime>
#include <nlohmann/json.hpp>

#include "io/csv.hpp"
#include "liquefy/version.hpp"

namespace liquefy::io {

namespace {

using nlohmann::json;

std::string iso8601_utc(std::chrono::system_clock::time_point t) {
  const auto since_epoch = t.time_since_epoch();
  const auto seconds = std::chrono::floor<std::chrono::seconds>(since_epoch);
  const auto millis =
      std::chrono::duration_cast<std::chrono::milliseconds>(since_epoch - seconds).count();
  const std::time_t tt = static_cast<std::time_t>(seconds.count());
  std::tm utc{};
  gmtime_r(&tt, &utc);
  return fmt::format("{:04}-{:02}-{:02}T{:02}:{:02}:{:02}.{:03}Z", utc.tm_year + 1900,
                     utc.tm_mon + 1, utc.tm_mday, utc.tm_hour, utc.tm_min, utc.tm_sec, millis);
}

/// Embedded JSON documents stay objects in run.json; text that is not JSON is kept as a
/// string (never lost) so a manifest written on an error path cannot itself fail.
json embed(const std::string& text) {
  if (text.empty()) return json::object();
  json parsed = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (parsed.is_discarded()) return json(text);
  return parsed;
}

}  // namespace

const char* to_string(RunStatus status) {
  switch (status) {
    case RunStatus::running:
      return "running";
    case RunStatus::ok:
      return "ok";
    case RunStatus::failed:
      return "failed";
    case RunStatus::interrupted:
      return "interrupted";
  }
  return "unknown";
}

std::string RunManifest::to_json() const {
  const bool finished = status != RunStatus::running;
  // A finished run without an explicit end time ends now; a running one has no end yet.
  const auto end = end_time != std::chrono::system_clock::time_point{}
                       ? end_time
                       : std::chrono::system_clock::now();
  json j;
  j["tool"] = "liquefy";
  j["version"] = kVersion;
  j["git_hash"] = kGitHash;
  j["command"] = command;
  j["result_type"] = result_type;
  j["case_file"] = case_file;
  j["case_name"] = case_name;
  j["overrides"] = overrides;
  j["case"] = embed(resolved_case_json);
  j["start_time"] = iso8601_utc(start_time);
  j["end_time"] = finished ? json(iso8601_utc(end)) : json(nullptr);
  j["wall_time_s"] = std::chrono::duration<double>(end - start_time).count();
  j["status"] = to_string(status);
  j["error"] = error_message;
  j["warnings"] = warnings;
  j["summary"] = embed(extra_json);
  // The environment that decides threads and how they wait (results do not depend on it;
  // run times do): null when unset.
  json environment = json::object();
  for (const char* name : {"OMP_NUM_THREADS", "OMP_WAIT_POLICY", "LIQUEFY_THREADS"}) {
    const char* value = std::getenv(name);
    environment[name] = value != nullptr ? json(value) : json(nullptr);
  }
  j["environment"] = environment;
  return j.dump(2) + "\n";
}

void RunManifest::write(const std::filesystem::path& directory) const {
  write_file_atomically(directory / "run.json", to_json());
}

}  // namespace liquefy::io
