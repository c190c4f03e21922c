#pragma once
// The solver-facing face of the material library: any model, held by value per zone or
// per lab specimen, updated through one function. Solvers never reach inside a model.
// Each function visits the model and calls that model's own overload (material/registry.hpp
// lists the models and what a model provides).

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>

#include "material/registry.hpp"
#include "material/update.hpp"

namespace liquefy::material {

using MaterialModel = Registry::Params;
using MaterialState = Registry::State;

struct MaterialUpdate {
  MaterialState state;
  UpdateInfo info;
  Mat6 tangent = Mat6::Zero();
};

/// Strain-driven update (compression positive). A state of another model's type is an
/// internal error (thrown), never silently reinterpreted.
MaterialUpdate update(const MaterialModel& model, const MaterialState& start,
                      const Sym3& strain_increment, const IntegrationOptions& options);
/// update() in place, for a solver updating thousands of states a step: `state` becomes the end
/// state unless the update failed (then it is left as it was), and the update's info comes back.
/// Bitwise the same end state and info as update(); no result is copied and no tangent formed
/// (whatever options.tangent asks).
UpdateInfo update_state(const MaterialModel& model, MaterialState& state,
                        const Sym3& strain_increment, const IntegrationOptions& options);

/// Effective stress of any state, compression positive [Pa].
Sym3 stress(const MaterialState& state);
double void_ratio(const MaterialState& state);

/// A fresh state of `model` at `stress` (compression positive, Pa) and `void_ratio`,
/// with internal variables initialised as the spec's stage switch prescribes.
MaterialState initial_state(const MaterialModel& model, const Sym3& stress, double void_ratio);

/// Short model name for logs and outputs ("linear_elastic", "sanisand", ...).
std::string_view model_name(const MaterialModel& model);

/// The state variables `state_variable` can report for `model`, in CSV column order.
std::span<const StateVariableInfo> state_variables(const MaterialModel& model);
/// Value of a named state variable; nullopt when the model has no such variable. Names that
/// need the model's constants (e.g. "psi") need the model overload.
std::optional<double> state_variable(const MaterialModel& model, const MaterialState& state,
                                     std::string_view name);
std::optional<double> state_variable(const MaterialState& state, std::string_view name);

/// f / p of a state against its model's yield surface (≤ 0 inside); nullopt for models
/// without one (linear elastic). Mohr–Coulomb: the largest plane value over max(|p|, c, 1 Pa).
std::optional<double> yield_function_ratio(const MaterialModel& model, const MaterialState& state);

/// Every field of a state on one line (full precision), for the message a solver writes when
/// an update comes back `failed`.
std::string describe(const MaterialState& state);

/// Returns a state with f ≈ 0 (Sloan et al. 2001) after a solver averaged several states;
/// states already inside the surface and models without one come back unchanged.
MaterialUpdate drift_correct(const MaterialModel& model, const MaterialState& state,
                             const IntegrationOptions& options);

/// A solver's averaged state back to its surface, in place: `inside` (unchanged) where
/// yield_function_ratio is nullopt or ≤ options.yield_tolerance, else drift_correct's result in
/// `state` (`corrected`) or `state` unchanged (`failed`). Bitwise the same as those two calls;
/// SANISAND evaluates f once and copies no result.
DriftOutcome drift_correct_if_outside(const MaterialModel& model, MaterialState& state,
                                      const IntegrationOptions& options);

}  // namespace liquefy::material
