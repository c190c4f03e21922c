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
    extra += fmt::format("{}\"{}\": {}", first ? "" : ", ", key, std::isfinite(value) ? fmt::format("{:.10g}", value) : "null");
    first = false;
  }
  extra += fmt::format("{}\"stop_reason\": \"{}\", \"warnings\": {}}}", first ? "" : ", ", summary.stop_reason,
                       summary.warnings.size());
  ctx.manifest.extra_json = extra;
}

const liquefy::app::Registrar registrar{liquefy::app::CaseCommand{
    .name = "dem",
    .description = "DEM: polydisperse spheres, isotropic compression and constant-volume cyclic triaxial test",
    .result_type = "dem",
    .run = run_dem}};

}  // namespace
