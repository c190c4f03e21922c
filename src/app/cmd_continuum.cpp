// `liquefy continuum case.toml`: the continuum platform (staged construction, pore fluid,
// dynamics).
#include <omp.h>

#include <cmath>
#include <cstdlib>

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "app/command.hpp"
#include "continuum/study.hpp"

namespace {

/// Threads of the zone loop for one run: OMP_NUM_THREADS when the user set it; else one when
/// the load average already fills the cores, else OpenMP's default (one per core). With
/// every core busy, a second thread makes each step wait at its barriers for a core: slower
/// than one thread even when it waits passively, many times slower when it spins
/// (bench/app/omp_wait_policy.sh). Results do not depend on the thread count. The previous
/// setting comes back afterwards (the Python module runs many cases in one process).
class RunThreads {
 public:
  RunThreads() : previous_(omp_get_max_threads()) {
    double load = 0.0;
    if (std::getenv("OMP_NUM_THREADS") == nullptr && getloadavg(&load, 1) == 1 &&
        load > omp_get_num_procs() - 0.5) {
      omp_set_num_threads(1);
    }
  }
  ~RunThreads() { omp_set_num_threads(previous_); }
  RunThreads(const RunThreads&) = delete;
  RunThreads& operator=(const RunThreads&) = delete;
  int count() const { return omp_get_max_threads(); }

 private:
  int previous_;
};

void run_continuum(liquefy::app::RunContext& ctx) {
  const RunThreads threads;
  liquefy::io::TableReader root = ctx.case_file.root();
  // Known before the run, so a study that fails part-way is still plotted as one.
  if (root.has("variant")) ctx.manifest.result_type = "continuum_study";
  const auto result =
      liquefy::continuum::run_continuum_case(ctx.case_file, root, ctx.out_dir, ctx.quiet);
  ctx.quantities = result.quantities;
  nlohmann::json summary;
  summary["interrupted"] = result.interrupted;
  summary["threads"] = threads.count();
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
  for (std::string& warning : liquefy::continuum::material_retry_warnings(result.quantities))
    warnings.push_back(std::move(warning));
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
