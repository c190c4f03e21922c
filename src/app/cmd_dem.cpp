// `liquefy dem case.toml`: DEM sample preparation and constant-volume cyclic triaxial test.
#include <cmath>
#include <cstdio>

#include <fmt/format.h>

#include "app/command.hpp"
#include "dem/case_reader.hpp"
#include "dem/run.hpp"

namespace {

void run_dem(liquefy::app::RunContext& ctx) {
  liquefy::io::TableReader root = ctx.case_file.root();
  const liquefy::dem::RunConfig config = liquefy::dem::read_run_config(root);
  root.finish();
  const liquefy::dem::RunSummary summary = liquefy::dem::run(config, ctx.out_dir, ctx.quiet);
  ctx.quantities = summary.quantities;
  std::string extra = "{";
  bool first = true;
  for (const auto& [key, value] : summary.quantities) {
    extra += fmt::format("{}\"{}\": {}", first ? "" : ", ", key,
                         std::isfinite(value) ? fmt::format("{:.10g}", value) : "null");
    first = false;
  }
  extra += fmt::format("{}\"stop_reason\": \"{}\", \"warnings\": {}}}", first ? "" : ", ",
                       summary.stop_reason, summary.warnings.size());
  ctx.manifest.extra_json = extra;
}

/// The whole case read and validated before the output folder exists; the quantities a run
/// reports are not listed in advance (checks on absent ones read "not reached").
std::optional<std::vector<std::string>> read_dem_case(liquefy::io::CaseFile& file) {
  liquefy::io::TableReader root = file.root();
  (void)liquefy::dem::read_run_config(root);
  root.finish();
  return std::nullopt;
}

const liquefy::app::Registrar registrar{liquefy::app::CaseCommand{
    .name = "dem",
    .description =
        "DEM: polydisperse spheres, isotropic compression and constant-volume cyclic triaxial test",
    .result_type = "dem",
    .run = run_dem,
    .read_case = read_dem_case,
    .example_override = "protocol.max_cycles=5"}};

}  // namespace
