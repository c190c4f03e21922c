#pragma once
// A study: several variants of one case run side by side and compared. Each [[variant]] is
// the case with its own `set = ["key=value", ...]` overrides (e.g. the reference model and
// SANISAND-Sf of the LEAP slope), run into its own folder `<out>/<name>/` (a complete run:
// history.csv, spectra.csv, VTK, run.json), in parallel when threads allow. The study writes
// summary.csv / summary.json: per variant the [summary] quantities of the statistics stage
// (largest displacement and where, lateral displacements relative to the base, peak r_u and
// excess pore pressure, S_a at a frequency), and the ratio of each variant to the first.
// A case without [[variant]] runs as one model and writes the same summary for it.

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "continuum/case_reader.hpp"
#include "continuum/slope_case.hpp"
#include "io/case_file.hpp"

namespace liquefy::continuum {

struct VariantSpec {
  std::string name;   ///< folder and quantity prefix
  std::string label;  ///< for tables and figures
  std::vector<std::string> overrides;
};

/// The [[variant]] tables of a case (empty without any): names are unique, [a-z0-9_-];
/// `[study] variants = [...]` keeps only the named ones.
std::vector<VariantSpec> read_variants(io::TableReader& root);

/// One summary row: quantity name (unit in the name) and value.
using SummaryRow = std::pair<std::string, double>;
/// The [summary] quantities of a finished run, from its quantities; absent ones are skipped.
std::vector<SummaryRow> summary_rows(const CaseConfig& config,
                                     const std::map<std::string, double>& quantities);

/// One warning per run (a variant's quantities are `<variant>.material_retries`) whose material
/// updates failed and were retried: the run went on, but its results rest on updates the default
/// integration could not take (docs/continuum.md, "Material update retries").
std::vector<std::string> material_retry_warnings(const std::map<std::string, double>& quantities);

/// `liquefy continuum`: one model, or every [[variant]] of the case (runner-owned keys
/// [reduced], [[check]] and `command` are accepted). Quantities of a variant are published as
/// `<variant>.<quantity>`, the summary as `summary.<variant>.<row>` and
/// `summary.ratio.<variant>.<row>` (variant / first variant).
SlopeRunResult run_continuum_case(const io::CaseFile& file, io::TableReader& root,
                                  const std::filesystem::path& out_dir, bool quiet);

}  // namespace liquefy::continuum
