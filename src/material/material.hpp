#pragma once
// The solver-facing face of the material library: any model, held by value per zone or
// per lab specimen, updated through one function. Solvers never reach inside a model.
//
// To add a model: give it Params/State types and a free `update(params, state, dε, options)`
// returning UpdateResult<State>, add both to the variants below and a StateOf specialization.

#include <string_view>
#include <variant>

#include "material/linear_elastic.hpp"
#include "material/update.hpp"

namespace liquefy::material {

template <class Params>
struct StateOf;
template <>
struct StateOf<LinearElasticParams> {
  using type = LinearElasticState;
};

using MaterialModel = std::variant<LinearElasticParams>;
using MaterialState = std::variant<LinearElasticState>;

struct MaterialUpdate {
  MaterialState state;
  UpdateInfo info;
  Mat6 tangent = Mat6::Zero();
};

/// Strain-driven update (compression positive). A state of another model's type is an
/// internal error (thrown), never silently reinterpreted.
MaterialUpdate update(const MaterialModel& model, const MaterialState& start,
                      const Sym3& strain_increment, const IntegrationOptions& options);

/// Effective stress of any state, compression positive [Pa].
Sym3 stress(const MaterialState& state);
double void_ratio(const MaterialState& state);

/// A fresh state of `model` at `stress` (compression positive, Pa) and `void_ratio`,
/// with internal variables initialised as the spec's stage switch prescribes.
MaterialState initial_state(const MaterialModel& model, const Sym3& stress, double void_ratio);

/// Short model name for logs and outputs ("linear_elastic", "sanisand", ...).
std::string_view model_name(const MaterialModel& model);

}  // namespace liquefy::material
