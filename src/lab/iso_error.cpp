#include "lab/iso_error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace liquefy::lab {

std::vector<IsoErrorPoint> iso_error_map(const material::MaterialModel& model,
                                         const material::MaterialState& start,
                                         const material::IntegrationOptions& tested,
                                         const IsoErrorOptions& options) {
  material::IntegrationOptions reference = tested;
  // The reference sub-increments are already far below any sub-stepping threshold.
  reference.substep_tolerance = std::numeric_limits<double>::infinity();
  reference.tangent = material::TangentKind::none;
  material::IntegrationOptions trial = tested;
  trial.tangent = material::TangentKind::none;

  std::vector<IsoErrorPoint> map;
  const int n = std::max(options.points, 2);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      IsoErrorPoint point;
      point.d_eps_a = options.max_strain * (-1.0 + 2.0 * i / (n - 1));
      point.d_eps_r = options.max_strain * (-1.0 + 2.0 * j / (n - 1));
      const Sym3 increment =
          tensor::from_components(point.d_eps_r, point.d_eps_r, point.d_eps_a, 0, 0, 0);
      const double size = std::max(std::abs(point.d_eps_a), std::abs(point.d_eps_r));
      if (size == 0.0) {
        map.push_back(point);
        continue;
      }
      const auto tested_result = material::update(model, start, increment, trial);
      point.substeps = tested_result.info.substeps;
      const int pieces =
          std::max(1, static_cast<int>(std::ceil(size / options.reference_increment)));
      material::MaterialState state = start;
      bool failed = tested_result.info.status == material::Status::failed;
      for (int k = 0; k < pieces && !failed; ++k) {
        auto step = material::update(model, state, increment / pieces, reference);
        failed = step.info.status == material::Status::failed;
        state = std::move(step.state);
      }
      point.failed = failed;
      const Sym3 exact = material::stress(state);
      const Sym3 difference = material::stress(tested_result.state) - exact;
      point.error =
          std::sqrt(tensor::contract(difference, difference) / tensor::contract(exact, exact));
      map.push_back(point);
    }
  }
  return map;
}

}  // namespace liquefy::lab
