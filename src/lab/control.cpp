#include "lab/control.hpp"

#include <fmt/format.h>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "material/linear_elastic.hpp"

namespace liquefy::lab {
namespace {

constexpr std::array<const char*, 6> kComponentNames{"xx", "yy", "zz", "xy", "yz", "xz"};

Voigt6 unit(int component) {
  Voigt6 row = Voigt6::Zero();
  row(component) = 1.0;
  return row;
}

void check_component(int component) {
  if (component < 0 || component > 5) {
    throw Error(ErrorKind::internal, fmt::format("component index {} outside 0..5", component));
  }
}

std::string labels(const std::vector<Condition>& conditions) {
  std::string text;
  for (const auto& condition : conditions) {
    if (!text.empty()) text += ", ";
    text += condition.label;
  }
  return text;
}

/// Rows of the linearised system: strain rows as they are, stress rows through `stiffness`.
Mat6 system_matrix(const std::vector<Condition>& conditions, const Mat6& stiffness) {
  Mat6 matrix;
  for (std::size_t i = 0; i < conditions.size(); ++i) {
    const auto& condition = conditions[i];
    const Eigen::Index r = static_cast<Eigen::Index>(i);
    if (condition.on == On::strain) {
      matrix.row(r) = condition.row.transpose();
    } else {
      matrix.row(r) = condition.row.transpose() * stiffness;
    }
  }
  return matrix;
}

/// Reciprocal condition estimate of an LU-factorised square matrix (cheap, 1-norm based).
double reciprocal_condition(const Mat6& matrix) {
  Eigen::FullPivLU<Mat6> lu(matrix);
  if (!lu.isInvertible()) return 0.0;
  const double norm = matrix.cwiseAbs().colwise().sum().maxCoeff();
  const double inverse_norm = lu.inverse().cwiseAbs().colwise().sum().maxCoeff();
  return 1.0 / (norm * inverse_norm);
}

struct Evaluation {
  material::MaterialUpdate update;
  Eigen::Matrix<double, 6, 1> residual;  ///< strain rows [-], stress rows [Pa]
  double stress_violation = 0.0;         ///< max |stress residual| [Pa]
  double strain_violation = 0.0;         ///< max |strain residual| [-]
};

}  // namespace

const char* component_name(int component) {
  check_component(component);
  return kComponentNames[static_cast<std::size_t>(component)];
}

Condition strain_component(int component, double increment) {
  check_component(component);
  return {On::strain, unit(component), increment,
          fmt::format("strain {}", component_name(component))};
}

Condition stress_component(int component, double increment_pa) {
  check_component(component);
  return {On::stress, unit(component), increment_pa,
          fmt::format("stress {}", component_name(component))};
}

Condition constant_volume() {
  Voigt6 row = Voigt6::Zero();
  row.head<3>().setOnes();
  return {On::strain, row, 0.0, "constant volume"};
}

Condition equal_lateral_strain() {
  Voigt6 row = Voigt6::Zero();
  row(0) = 1.0;
  row(1) = -1.0;
  return {On::strain, row, 0.0, "equal lateral strains"};
}

Condition deviatoric_stress_held(int component) {
  if (component < 0 || component > 2) {
    throw Error(ErrorKind::internal, "deviatoric normal stress needs a normal component");
  }
  Voigt6 row = Voigt6::Zero();
  row.head<3>().setConstant(-1.0 / 3.0);
  row(component) += 1.0;
  return {On::stress, row, 0.0,
          fmt::format("deviatoric stress {} held", component_name(component))};
}

StepControl::StepControl(std::vector<Condition> conditions) : conditions_(std::move(conditions)) {
  if (conditions_.size() != 6) {
    throw input_error(fmt::format("a step needs exactly six conditions (one per strain/stress "
                                  "component or constraint), got {}: {}",
                                  conditions_.size(), labels(conditions_)),
                      {.key = "controls", .value = labels(conditions_), .allowed = "6 conditions"});
  }
  // A component fixed both in strain and in stress is a contradiction even where the
  // algebra would admit it (it silently frees another component).
  std::array<int, 6> unit_on_strain{}, unit_on_stress{};
  for (const auto& condition : conditions_) {
    Eigen::Index index = 0;
    if ((condition.row.array() != 0.0).count() == 1) {
      condition.row.cwiseAbs().maxCoeff(&index);
      ++(condition.on == On::strain ? unit_on_strain
                                    : unit_on_stress)[static_cast<std::size_t>(index)];
    }
  }
  for (std::size_t i = 0; i < 6; ++i) {
    if (unit_on_strain[i] + unit_on_stress[i] > 1) {
      const int component = static_cast<int>(i);
      throw input_error(
          fmt::format("component {} is controlled twice (strain and stress, or the same control "
                      "twice); each component is either strain- or stress-controlled",
                      component_name(component)),
          {.key = fmt::format("controls.{}", component_name(component)),
           .value = labels(conditions_),
           .allowed = "one control per component"});
    }
  }
  // Any isotropic stiffness with positive moduli exposes contradictions that do not depend on
  // the material (a component both fixed in strain and in stress, an undrained stage whose
  // normal stresses are all prescribed, two identical constraints).
  const Mat6 reference = material::elastic_stiffness(1.0, 0.6);
  if (reciprocal_condition(system_matrix(conditions_, reference)) < 1e-10) {
    throw input_error(
        "the controls contradict each other or leave a component undetermined (for example a "
        "component both strain- and stress-controlled, or an undrained stage with every normal "
        "stress prescribed)",
        {.key = "controls", .value = labels(conditions_), .allowed = "six independent conditions"});
  }
  Mat6 strain_rows = Mat6::Zero();
  Voigt6 targets = Voigt6::Zero();
  for (std::size_t i = 0; i < conditions_.size(); ++i) {
    const Eigen::Index r = static_cast<Eigen::Index>(i);
    if (conditions_[i].on == On::stress) {
      ++stress_rows_;
    } else {
      strain_rows.row(r) = conditions_[i].row.transpose();
      targets(r) = conditions_[i].target;
    }
  }
  if (stress_rows_ == 0) direct_strain_ = strain_rows.fullPivLu().solve(targets);
}

StepControl StepControl::aiming_at(const std::vector<double>& goals,
                                   const Voigt6& current_stress) const {
  StepControl copy = *this;
  for (std::size_t i = 0; i < copy.conditions_.size() && i < goals.size(); ++i) {
    auto& condition = copy.conditions_[i];
    if (condition.on == On::stress) condition.target = goals[i] - condition.row.dot(current_stress);
  }
  return copy;
}

std::vector<double> StepControl::stress_values(const Voigt6& stress) const {
  std::vector<double> values(conditions_.size(), 0.0);
  for (std::size_t i = 0; i < conditions_.size(); ++i) {
    if (conditions_[i].on == On::stress) values[i] = conditions_[i].row.dot(stress);
  }
  return values;
}

StepControl StepControl::scaled(double factor) const {
  StepControl copy = *this;
  for (auto& condition : copy.conditions_) condition.target *= factor;
  copy.direct_strain_ *= factor;
  return copy;
}

StepSolution solve_step(const material::MaterialModel& model, const material::MaterialState& start,
                        const StepControl& control, const Voigt6& guess,
                        const material::IntegrationOptions& integration,
                        const SolverOptions& options) {
  const Voigt6 start_stress = tensor::to_voigt_stress(material::stress(start));
  StepSolution solution{start, {}, Voigt6::Zero(), 0, 0.0, false, {}};

  if (control.all_strain()) {
    material::IntegrationOptions plain = integration;
    plain.tangent = material::TangentKind::none;
    auto update = material::update(
        model, start, tensor::from_voigt_engineering_strain(control.direct_strain()), plain);
    solution.iterations = 1;
    solution.strain_increment = control.direct_strain();
    solution.info = update.info;
    if (update.info.status == material::Status::failed) {
      solution.failure = "the material update failed";
      return solution;
    }
    solution.state = std::move(update.state);
    solution.converged = true;
    return solution;
  }

  const auto& conditions = control.conditions();
  const double p_start = start_stress.head<3>().mean();
  const double stress_tolerance =
      options.relative_tolerance * std::max(std::abs(p_start), 1e3) + options.absolute_tolerance;
  double strain_scale = 0.0;
  for (const auto& condition : conditions) {
    if (condition.on == On::strain)
      strain_scale = std::max(strain_scale, std::abs(condition.target));
  }
  // Strain rows are linear: after one correction they hold to round-off of the increment.
  auto strain_tolerance = [&](const Voigt6& strain) {
    return 1e-12 * std::max(strain_scale, strain.cwiseAbs().maxCoeff()) + 1e-20;
  };

  material::IntegrationOptions with_tangent = integration;
  with_tangent.tangent = material::TangentKind::elastoplastic;
  material::IntegrationOptions without_tangent = integration;
  without_tangent.tangent = material::TangentKind::none;

  auto evaluate = [&](const Voigt6& strain, bool tangent) {
    Evaluation e{material::update(model, start, tensor::from_voigt_engineering_strain(strain),
                                  tangent ? with_tangent : without_tangent),
                 {},
                 0.0,
                 0.0};
    ++solution.iterations;
    const Voigt6 stress_increment =
        tensor::to_voigt_stress(material::stress(e.update.state)) - start_stress;
    for (std::size_t i = 0; i < conditions.size(); ++i) {
      const auto& c = conditions[i];
      const double value = c.row.dot(c.on == On::strain ? strain : stress_increment) - c.target;
      e.residual(static_cast<Eigen::Index>(i)) = value;
      if (c.on == On::strain) {
        e.strain_violation = std::max(e.strain_violation, std::abs(value));
      } else {
        e.stress_violation = std::max(e.stress_violation, std::abs(value));
      }
    }
    return e;
  };

  // Strain rows are compared with stress rows in the line search through a stiffness scale.
  double stiffness_scale = 1.0;
  auto merit = [&](const Evaluation& e) {
    double sum = 0.0;
    for (std::size_t i = 0; i < conditions.size(); ++i) {
      const double r = e.residual(static_cast<Eigen::Index>(i)) *
                       (conditions[i].on == On::strain ? stiffness_scale : 1.0);
      sum += r * r;
    }
    return sum;
  };

  Voigt6 strain = guess;
  bool use_tangent = true;
  Evaluation current = evaluate(strain, use_tangent);
  bool scale_set = false;

  while (true) {
    if (current.update.info.status == material::Status::failed) {
      solution.failure = "the material update failed";
      break;
    }
    if (current.stress_violation <= stress_tolerance &&
        current.strain_violation <= strain_tolerance(strain)) {
      solution.converged = true;
      break;
    }
    if (solution.iterations >= options.max_iterations) break;
    Mat6 stiffness = current.update.tangent;
    if (!use_tangent || !stiffness.allFinite() || stiffness.isZero(0.0)) {
      use_tangent = false;
      // Finite-difference Jacobian: robust when a model offers no (or a poor) tangent.
      const double h = 1e-6 * std::max(strain.cwiseAbs().maxCoeff(), 1e-6);
      const Voigt6 base = tensor::to_voigt_stress(material::stress(current.update.state));
      for (int j = 0; j < 6; ++j) {
        Voigt6 perturbed = strain;
        perturbed(j) += h;
        auto probe = material::update(
            model, start, tensor::from_voigt_engineering_strain(perturbed), without_tangent);
        ++solution.iterations;
        stiffness.col(j) = (tensor::to_voigt_stress(material::stress(probe.state)) - base) / h;
      }
    }
    const Mat6 jacobian = system_matrix(conditions, stiffness);
    if (!scale_set) {
      stiffness_scale = std::max(1.0, stiffness.cwiseAbs().maxCoeff());
      scale_set = true;
    }
    Eigen::PartialPivLU<Mat6> lu(jacobian);
    const Voigt6 correction = -lu.solve(current.residual);
    if (!correction.allFinite()) {
      if (!use_tangent) {
        solution.failure = "singular Jacobian of the controls";
        break;
      }
      use_tangent = false;
      continue;
    }
    const double current_merit = merit(current);
    double lambda = 1.0;
    bool accepted = false;
    for (int backtrack = 0; backtrack < 8 && solution.iterations < options.max_iterations;
         ++backtrack) {
      Evaluation trial = evaluate(strain + lambda * correction, use_tangent);
      if (trial.update.info.status != material::Status::failed && merit(trial) < current_merit) {
        strain += lambda * correction;
        current = std::move(trial);
        accepted = true;
        break;
      }
      lambda *= 0.5;
    }
    if (!accepted) {
      if (use_tangent) {
        use_tangent = false;  // retry the same point with the finite-difference Jacobian
        continue;
      }
      solution.failure = "no descent along the Newton direction (line search exhausted)";
      break;
    }
  }
  const bool material_failed = current.update.info.status == material::Status::failed;
  if (!solution.converged && !material_failed &&
      current.stress_violation <= options.loose_tolerance * std::max(std::abs(p_start), 1e3) &&
      current.strain_violation <= 1e3 * strain_tolerance(strain)) {
    solution.converged = true;
    solution.loose = true;
  }
  if (!solution.converged && solution.failure.empty()) {
    solution.failure = fmt::format("no convergence in {} material updates", options.max_iterations);
  }
  solution.residual = current.stress_violation;
  solution.info = current.update.info;
  solution.strain_increment = strain;
  if (solution.converged) solution.state = std::move(current.update.state);
  return solution;
}

}  // namespace liquefy::lab
