#include "io/run_manifest.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>

#include "liquefy/version.hpp"

namespace {

namespace fs = std::filesystem;
using liquefy::io::RunManifest;
using liquefy::io::RunStatus;
using nlohmann::json;

TEST(RunManifest, WritesParsableManifestWithEverything) {
  const fs::path dir =
      fs::temp_directory_path() / ("liquefy_io_manifest_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  RunManifest m;
  m.command = "lab";
  m.result_type = "lab";
  m.case_file = "examples/lab/01.toml";
  m.case_name = "01";
  m.overrides = {"stage.0.csr=0.2"};
  m.resolved_case_json = R"({"material": {"nu": 0.3}})";
  m.extra_json = R"({"cycles": 12})";
  m.start_time = std::chrono::system_clock::time_point(std::chrono::seconds(1700000000)) +
                 std::chrono::milliseconds(250);
  m.end_time = m.start_time + std::chrono::milliseconds(1500);
  m.status = RunStatus::ok;
  m.write(dir);
  std::ifstream in(dir / "run.json");
  const json j = json::parse(in);
  EXPECT_EQ(j["version"], liquefy::kVersion);
  EXPECT_EQ(j["git_hash"], liquefy::kGitHash);
  EXPECT_EQ(j["command"], "lab");
  EXPECT_EQ(j["result_type"], "lab");
  EXPECT_EQ(j["case_file"], "examples/lab/01.toml");
  EXPECT_EQ(j["case_name"], "01");
  EXPECT_EQ(j["overrides"], json::array({"stage.0.csr=0.2"}));
  ASSERT_TRUE(j["case"].is_object());
  EXPECT_DOUBLE_EQ(j["case"]["material"]["nu"].get<double>(), 0.3);
  EXPECT_EQ(j["summary"]["cycles"], 12);
  EXPECT_EQ(j["start_time"], "2023-11-14T22:13:20.250Z");
  EXPECT_EQ(j["end_time"], "2023-11-14T22:13:21.750Z");
  EXPECT_DOUBLE_EQ(j["wall_time_s"].get<double>(), 1.5);
  EXPECT_EQ(j["status"], "ok");
  EXPECT_EQ(j["error"], "");
  fs::remove_all(dir);
}

TEST(RunManifest, RunningHasNoEndTimeAndFailedCarriesMessage) {
  RunManifest m;
  json j = json::parse(m.to_json());
  EXPECT_EQ(j["status"], "running");
  EXPECT_TRUE(j["end_time"].is_null());
  EXPECT_GE(j["wall_time_s"].get<double>(), 0.0);
  EXPECT_TRUE(std::regex_match(j["start_time"].get<std::string>(),
                               std::regex(R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}Z)")));
  m.status = RunStatus::failed;
  m.error_message = "case.toml:3:1: bad";
  j = json::parse(m.to_json());
  EXPECT_EQ(j["status"], "failed");
  EXPECT_EQ(j["error"], "case.toml:3:1: bad");
  EXPECT_TRUE(j["end_time"].is_string());
}

TEST(RunManifest, NonJsonSummaryKeptAsText) {
  RunManifest m;
  m.extra_json = "not json";
  m.status = RunStatus::interrupted;
  const json j = json::parse(m.to_json());
  EXPECT_EQ(j["summary"], "not json");
  EXPECT_EQ(j["status"], "interrupted");
}

}  // namespace
