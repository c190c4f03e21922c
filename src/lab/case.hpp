#pragma once
// A lab case file (TOML) → LabTest. Keys are listed in docs/lab.md; every value is validated
// with a message naming the key, the value and the allowed range.

#include <optional>
#include <string>
#include <vector>

#include "io/case_file.hpp"
#include "lab/iso_error.hpp"
#include "lab/protocol.hpp"

namespace liquefy::lab {

struct OutputOptions {
  long every = 1;  ///< write every n-th step to results.csv (reversals and stage ends always)
};

struct LabCase {
  LabTest test;
  OutputOptions output;
  std::string model_label;  ///< "sanisand-sf (ottawa-f65)", "linear_elastic", ...
  std::vector<std::string> warnings;  ///< parameters outside their calibrated range
  /// [iso_error]: after the stages, an iso-error map from the final state (iso_error.csv).
  std::optional<IsoErrorOptions> iso_error;
};

/// [material]: `model = "sanisand"` (default) with `preset`, `sf`, `overshooting` and any
/// parameter override by its table key, or `model = "linear_elastic"` with
/// `bulk_modulus_mpa` + `shear_modulus_mpa` (or `young_modulus_mpa` + `poisson_ratio`).
material::MaterialModel read_material(io::TableReader table, std::vector<std::string>* warnings,
                                      std::string* label);

/// Reads [material], [initial], [[stage]], [integration], [solver], [output]. Leaves [sweep]
/// to the sweep reader (marks it known) and does not call root.finish().
LabCase read_lab_case(io::TableReader& root);

}  // namespace liquefy::lab
