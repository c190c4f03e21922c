// `liquefy continuum case.toml`: the continuum platform (staged construction, pore fluid,
// dynamics).
#include <cmath>

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "app/command.hpp"
#include "continuum/study.hpp"

namespace {

void run_continuum(liquefy::app::RunContext& ctx) {
  liquefy::io::TableReader root = ctx.case_file.root();
  // Known before the run, so a study that fails part-way is still plotted as one.
  if (root.has("variant")) ctx.manifest.result_type = "continuum_study";
  const auto result =
      liquefy::continuum::run_continuum_case(ctx.case_file, root, ctx.out_dir, ctx.quiet);
  ctx.quantities = result.quantities;
  nlohmann::json summary;
  summary["interrupted"] = result.interrupted;
  summary["quantities"] = result.quantities.size();
  // Every [[material]] with its parameters as used (preset values and defaults included).
  summary["materials"] = nlohmann::json::array();
  std::vector<std::string> warnings;
  for (const auto& m : result.materials) {
    nlohmann::json entry = liquefy::material::material_json(m.spec);
    entry["name"] = m.name;
    entry["group"] = m.group;
    summary["materials"].push_back(entry);
    warnings.insert(warnings.end(), m.spec.warnings.begin(), m.spec.warnings.end());
  }
  summary["warnings"] = warnings;
  ctx.warnings.insert(ctx.warnings.end(), warnings.begin(), warnings.end());
  ctx.manifest.extra_json = summary.dump();
  ctx.manifest.result_type = result.result_type;
}

const liquefy::app::Registrar registrar{liquefy::app::CaseCommand{
    .name = "continuum",
    .description =
        "continuum: explicit coupled dynamic finite differences (columns, slopes, LEAP-UCD-2017)",
    .result_type = "continuum",
    .run = run_continuum,
    .example_override = "gravity=9.81"}};

}  // namespace
