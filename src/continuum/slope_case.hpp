#pragma once
// `liquefy continuum case.toml`: a continuum model described entirely by its case file — mesh,
// materials, fluid, motions, recorders and a sequence of stages (docs/continuum.md lists
// every key). The LEAP-UCD-2017 slope and the verification problems are all such cases.

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "io/case_file.hpp"
#include "material/reader.hpp"

namespace liquefy::continuum {

/// One [[material]] entry as read (for run.json).
struct MaterialRecord {
  std::string name;
  std::string group;
  material::MaterialSpec spec;
};

struct SlopeRunResult {
  /// Scalar results for [[check]] entries (see docs/continuum.md, "Quantities").
  std::map<std::string, double> quantities;
  bool interrupted = false;
  std::vector<MaterialRecord> materials;  ///< every [[material]], in file order
  /// run.json's result_type: "continuum", or "continuum_study" for a case with [[variant]]s.
  std::string result_type = "continuum";
};

/// Reads the case (calling root.finish()), runs every stage, writes history.csv, motion and
/// spectra CSVs and VTK snapshots to `out_dir`. Input errors name the key; a material
/// failure stops the run with zone, stage, time and state after finalizing the outputs.
SlopeRunResult run_slope_case(io::TableReader& root, const std::filesystem::path& out_dir,
                              bool quiet);

}  // namespace liquefy::continuum
