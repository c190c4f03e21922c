#pragma once
// A lab case file (TOML) → LabTest. Keys are listed in docs/lab.md; every value is validated
// with a message naming the key, the value and the allowed range.

#include <optional>
#include <string>
#include <vector>

#include "io/case_file.hpp"
#include "lab/iso_error.hpp"
#include "lab/protocol.hpp"
#include "material/reader.hpp"

namespace liquefy::lab {

/// Which steps results.csv keeps ([output]; StepDecimator applies it). Always: step 0, every
/// reversal, every step a stage's r_u first reaches its r_u_threshold, every unreliable step
/// and the last step of each stage. Besides those, a step when one of the set criteria holds.
struct OutputOptions {
  long every = 0;               ///< every n-th step (0: not a criterion)
  double strain_change = 5e-6;  ///< a strain component moved this much since the last row (0: off)
  double stress_change =
      100.0;  ///< [Pa] a stress component moved this much since the last row (0: off)
};

struct LabCase {
  LabTest test;
  OutputOptions output;
  std::string model_label;  ///< "sanisand-sf (ottawa-f65)", "linear_elastic", ...
  /// Parameters outside their typical range, an initial state outside [e_min, e_max], ...
  std::vector<std::string> warnings;
  /// [material] + [integration] as read (material/reader.hpp): resolved parameters for run.json.
  material::MaterialSpec material;
  /// [iso_error]: after the stages, an iso-error map from the final state (iso_error.csv).
  std::optional<IsoErrorOptions> iso_error;
};

/// Reads [material] and [integration] (through material::read_material), [initial],
/// [[stage]], [solver], [output]. Leaves [sweep]
/// to the sweep reader (marks it known) and does not call root.finish().
LabCase read_lab_case(io::TableReader& root);

}  // namespace liquefy::lab
