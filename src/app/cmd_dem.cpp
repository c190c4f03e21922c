// `liquefy dem case.toml`: DEM sample preparation and constant-volume cyclic triaxial test.
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <string>

#include <fmt/format.h>

#include "app/command.hpp"
#include "dem/case_reader.hpp"
#include "dem/run.hpp"

namespace {

/// "liquefied at N = 11.5, final r_u = 0.987, ε_q = 4.1 % after 12 cycles", or the prepared
/// sample's state when the run did not shear.
std::string dem_headline(const std::map<std::string, double>& q) {
  auto value = [&q](const char* name) -> std::optional<double> {
    const auto it = q.find(name);
    if (it == q.end() || !std::isfinite(it->second)) return std::nullopt;
    return it->second;
  };
  std::string text;
  // A run that never sheared (prepare_only, or stopped in preparation) reports the sample.
  if (const auto cycles = value("cycles"); cycles && *cycles > 0) {
    const auto n = value("cycles_to_liquefaction");
    text = n ? fmt::format("liquefied at N = {:g}", *n)
             : fmt::format("not liquefied in N = {:g}", *cycles);
    if (const auto r_u = value("final.r_u")) text += fmt::format(", final r_u = {:.3g}", *r_u);
    if (const auto eps_q = value("final.eps_q"))
      text += fmt::format(", ε_q = {:.3g} %", 100 * *eps_q);
  } else {
    if (const auto e = value("final.void_ratio")) text = fmt::format("sample e = {:.4g}", *e);
    if (const auto p = value("final.p_kpa"))
      text += fmt::format("{}p = {:.4g} kPa", text.empty() ? "" : ", ", *p);
    if (const auto z = value("final.z_1"))
      text += fmt::format("{}coordination number z = {:.3g}", text.empty() ? "" : ", ", *z);
  }
  return text;
}

void run_dem(liquefy::app::RunContext& ctx) {
  liquefy::io::TableReader root = ctx.case_file.root();
  const liquefy::dem::RunConfig config = liquefy::dem::read_run_config(root);
  root.finish();
  const liquefy::dem::RunSummary summary = liquefy::dem::run(config, ctx.out_dir, ctx.quiet);
  ctx.quantities = summary.quantities;
  ctx.headline = dem_headline(summary.quantities);
  // Into run.json's warnings, as the lab and continuum runs do (the count stays in summary).
  ctx.warnings.insert(ctx.warnings.end(), summary.warnings.begin(), summary.warnings.end());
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
