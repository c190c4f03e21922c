#include "material/material.hpp"

#include "core/error.hpp"

namespace liquefy::material {

MaterialUpdate update(const MaterialModel& model, const MaterialState& start,
                      const Sym3& strain_increment, const IntegrationOptions& options) {
  return std::visit(
      [&](const auto& params) -> MaterialUpdate {
        using State = typename StateOf<std::decay_t<decltype(params)>>::type;
        const State* state = std::get_if<State>(&start);
        if (state == nullptr) {
          throw Error(ErrorKind::internal, "material state does not belong to the zone's model");
        }
        auto result = material::update(params, *state, strain_increment, options);
        return {std::move(result.state), result.info, result.tangent};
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
        using Params = std::decay_t<decltype(params)>;
        if constexpr (std::is_same_v<Params, LinearElasticParams>) {
          return LinearElasticState{stress, void_ratio};
        }
      },
      model);
}

std::string_view model_name(const MaterialModel& model) {
  return std::visit(
      [](const auto& params) -> std::string_view {
        using Params = std::decay_t<decltype(params)>;
        if constexpr (std::is_same_v<Params, LinearElasticParams>) return "linear_elastic";
      },
      model);
}

}  // namespace liquefy::material
