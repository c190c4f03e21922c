#include "material/material.hpp"

#include <utility>

#include <fmt/format.h>

#include "core/error.hpp"
#include "material/model_support.hpp"

namespace liquefy::material {
namespace {
template <class Params>
using StateFor = typename StateOf<Params>::type;

template <class Params>
const StateFor<Params>& state_of(const MaterialState& state) {
  const auto* typed = std::get_if<StateFor<Params>>(&state);
  if (typed == nullptr) {
    throw Error(ErrorKind::internal, "material state does not belong to the zone's model");
  }
  return *typed;
}
/// The same, for the in-place paths that change the state.
template <class Params>
StateFor<Params>& state_of(MaterialState& state) {
  return const_cast<StateFor<Params>&>(state_of<Params>(std::as_const(state)));
}

template <class Result>
MaterialUpdate to_material_update(Result&& result) {
  return {std::move(result.state), result.info, result.tangent};
}
}  // namespace

// Every function below visits the model (or state) and calls the overload of that model's
// type (declared in its <model>_model.hpp): one overload per model, no chain over types.

MaterialUpdate update(const MaterialModel& model, const MaterialState& start,
                      const Sym3& strain_increment, const IntegrationOptions& options) {
  return std::visit(
      [&](const auto& params) -> MaterialUpdate {
        using Params = std::decay_t<decltype(params)>;
        return to_material_update(
            material::update(params, state_of<Params>(start), strain_increment, options));
      },
      model);
}

UpdateInfo update_state(const MaterialModel& model, MaterialState& state,
                        const Sym3& strain_increment, const IntegrationOptions& options) {
  const IntegrationOptions* used = &options;
  IntegrationOptions no_tangent;
  if (options.tangent != TangentKind::none) {
    no_tangent = options;
    no_tangent.tangent = TangentKind::none;
    used = &no_tangent;
  }
  return std::visit(
      [&](const auto& params) -> UpdateInfo {
        using Params = std::decay_t<decltype(params)>;
        StateFor<Params>* typed = &state_of<Params>(state);
        // A model with an in-place update (no result copied, no tangent formed) uses it.
        if constexpr (requires(StateFor<Params> & s) {
                        material::update_in_place(params, s, strain_increment, *used);
                      }) {
          return material::update_in_place(params, *typed, strain_increment, *used);
        } else {
          auto result = material::update(params, *typed, strain_increment, *used);
          if (result.info.status != Status::failed) *typed = result.state;
          return result.info;
        }
      },
      model);
}

Sym3 stress(const MaterialState& state) {
  return std::visit([](const auto& s) -> Sym3 { return s.stress; }, state);
}

double void_ratio(const MaterialState& state) {
  return std::visit([](const auto& s) { return s.void_ratio; }, state);
}

MaterialState initial_state(const MaterialModel& model, const Sym3& stress, double void_ratio) {
  return std::visit(
      [&](const auto& params) -> MaterialState {
        return material::initial_state(params, stress, void_ratio);
      },
      model);
}

std::string_view model_name(const MaterialModel& model) {
  return std::visit([](const auto& params) { return material::model_name(params); }, model);
}

std::span<const StateVariableInfo> state_variables(const MaterialModel& model) {
  return std::visit([](const auto& params) { return material::state_variables(params); }, model);
}

std::optional<double> state_variable(const MaterialState& state, std::string_view name) {
  return std::visit([&](const auto& s) { return material::state_variable(s, name); }, state);
}

std::optional<double> state_variable(const MaterialModel& model, const MaterialState& state,
                                     std::string_view name) {
  return std::visit(
      [&](const auto& params) {
        using Params = std::decay_t<decltype(params)>;
        return material::state_variable(params, state_of<Params>(state), name);
      },
      model);
}

std::string describe(const MaterialState& state) {
  return std::visit(
      [](const auto& s) -> std::string {
        return fmt::format("stress (xx,yy,zz,xy,yz,xz) Pa = {}, e = {:.17g}{}",
                           support::components(s.stress), s.void_ratio,
                           material::describe_variables(s));
      },
      state);
}

std::optional<double> yield_function_ratio(const MaterialModel& model, const MaterialState& state) {
  return std::visit(
      [&](const auto& params) {
        using Params = std::decay_t<decltype(params)>;
        return material::yield_function_ratio(params, state_of<Params>(state));
      },
      model);
}

MaterialUpdate drift_correct(const MaterialModel& model, const MaterialState& state,
                             const IntegrationOptions& options) {
  return std::visit(
      [&](const auto& params) -> MaterialUpdate {
        using Params = std::decay_t<decltype(params)>;
        return to_material_update(
            material::drift_correct(params, state_of<Params>(state), options));
      },
      model);
}

DriftOutcome drift_correct_if_outside(const MaterialModel& model, MaterialState& state,
                                      const IntegrationOptions& options) {
  return std::visit(
      [&](const auto& params) -> DriftOutcome {
        using Params = std::decay_t<decltype(params)>;
        StateFor<Params>* typed = &state_of<Params>(state);
        if constexpr (requires { material::drift_correct_if_outside(params, *typed, options); }) {
          return material::drift_correct_if_outside(params, *typed, options);
        } else {
          const auto ratio = material::yield_function_ratio(params, *typed);
          if (!ratio || *ratio <= options.yield_tolerance) return DriftOutcome::inside;
          auto corrected = material::drift_correct(params, *typed, options);
          if (corrected.info.status == Status::failed) return DriftOutcome::failed;
          *typed = std::move(corrected.state);
          return DriftOutcome::corrected;
        }
      },
      model);
}

std::vector<const ModelDescription*> model_descriptions() {
  std::vector<const ModelDescription*> out;
  for_each_model([&](auto model) { out.push_back(&decltype(model)::type::description()); });
  return out;
}

const ModelDescription* find_model_description(std::string_view name) {
  for (const ModelDescription* d : model_descriptions()) {
    if (d->name == name) return d;
  }
  return nullptr;
}

}  // namespace liquefy::material
