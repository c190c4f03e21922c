#include "material/material.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include <fmt/format.h>

#include "core/error.hpp"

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

constexpr std::array<StateVariableInfo, 3> kLinearElasticVariables{{
    {"p", "p", "Pa", "mean effective stress"},
    {"q", "q", "Pa", "deviatoric stress sqrt(3 J2)"},
    {"e", "e", "-", "void ratio"},
}};

constexpr std::array<StateVariableInfo, 4> kMohrCoulombVariables{{
    {"p", "p", "Pa", "mean effective stress"},
    {"q", "q", "Pa", "deviatoric stress sqrt(3 J2)"},
    {"e", "e", "-", "void ratio"},
    {"plastic_multiplier", "Σ Δγ", "-", "accumulated plastic multiplier"},
}};

constexpr std::array<StateVariableInfo, 21> kSanisandVariables{{
    {"p", "p", "Pa", "mean effective stress"},
    {"q", "q", "Pa", "deviatoric stress sqrt(3 J2)"},
    {"e", "e", "-", "void ratio"},
    {"psi", "ψ", "-", "state parameter e - e_c"},
    {"l", "l", "-", "strain liquefaction factor"},
    {"z_norm", "|z|", "-", "norm of the fabric-dilatancy tensor"},
    {"eq_plastic_strain", "e_eq^p", "-",
     "equivalent plastic deviatoric strain since the last reversal"},
    {"p_in", "p_in", "Pa", "mean effective stress at the last reversal"},
    {"alpha_xx", "α_xx", "-", "back-stress ratio"},
    {"alpha_yy", "α_yy", "-", "back-stress ratio"},
    {"alpha_zz", "α_zz", "-", "back-stress ratio"},
    {"alpha_xy", "α_xy", "-", "back-stress ratio"},
    {"alpha_yz", "α_yz", "-", "back-stress ratio"},
    {"alpha_xz", "α_xz", "-", "back-stress ratio"},
    {"z_xx", "z_xx", "-", "fabric-dilatancy tensor"},
    {"z_yy", "z_yy", "-", "fabric-dilatancy tensor"},
    {"z_zz", "z_zz", "-", "fabric-dilatancy tensor"},
    {"z_xy", "z_xy", "-", "fabric-dilatancy tensor"},
    {"z_yz", "z_yz", "-", "fabric-dilatancy tensor"},
    {"z_xz", "z_xz", "-", "fabric-dilatancy tensor"},
    {"alpha_in_norm", "|α_in|", "-", "norm of the back-stress ratio at the last reversal"},
}};

/// "xx".."xz" suffix → Voigt index, -1 when not a component name.
int component_index(std::string_view suffix) {
  constexpr std::array<std::string_view, 6> names{"xx", "yy", "zz", "xy", "yz", "xz"};
  for (int i = 0; i < 6; ++i) {
    if (names[static_cast<std::size_t>(i)] == suffix) return i;
  }
  return -1;
}

std::optional<double> tensor_component(const Sym3& a, std::string_view name,
                                       std::string_view prefix) {
  if (name.size() != prefix.size() + 2 || name.substr(0, prefix.size()) != prefix) {
    return std::nullopt;
  }
  const int index = component_index(name.substr(prefix.size()));
  if (index < 0) return std::nullopt;
  return tensor::to_voigt_stress(a)(index);
}

std::optional<double> common_variable(const Sym3& stress, double e, std::string_view name) {
  if (name == "p") return tensor::mean(stress);
  if (name == "q") return tensor::von_mises(stress);
  if (name == "e") return e;
  return std::nullopt;
}

std::optional<double> sanisand_variable(const SanisandState& s, std::string_view name) {
  if (auto value = common_variable(s.stress, s.void_ratio, name)) return value;
  if (name == "l") return s.liquefaction_factor;
  if (name == "z_norm") return tensor::norm(s.fabric);
  if (name == "eq_plastic_strain") return s.eq_plastic_strain;
  if (name == "p_in") return s.p_in;
  if (name == "alpha_in_norm") return tensor::norm(s.alpha_in);
  if (auto value = tensor_component(s.alpha, name, "alpha_")) return value;
  if (auto value = tensor_component(s.fabric, name, "z_")) return value;
  return std::nullopt;
}
}  // namespace

MaterialUpdate update(const MaterialModel& model, const MaterialState& start,
                      const Sym3& strain_increment, const IntegrationOptions& options) {
  return std::visit(
      [&](const auto& params) -> MaterialUpdate {
        using Params = std::decay_t<decltype(params)>;
        auto result = material::update(params, state_of<Params>(start), strain_increment, options);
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
        } else if constexpr (std::is_same_v<Params, MohrCoulombParams>) {
          return MohrCoulombState{stress, void_ratio, 0.0};
        } else {
          return sanisand_initial_state(params, stress, void_ratio);
        }
      },
      model);
}

std::string_view model_name(const MaterialModel& model) {
  return std::visit(
      [](const auto& params) -> std::string_view {
        using Params = std::decay_t<decltype(params)>;
        if constexpr (std::is_same_v<Params, LinearElasticParams>) {
          return "linear_elastic";
        } else if constexpr (std::is_same_v<Params, MohrCoulombParams>) {
          return "mohr_coulomb";
        } else {
          return params.sf ? "sanisand_sf" : "sanisand";
        }
      },
      model);
}

std::span<const StateVariableInfo> state_variables(const MaterialModel& model) {
  return std::visit(
      [](const auto& params) -> std::span<const StateVariableInfo> {
        using Params = std::decay_t<decltype(params)>;
        if constexpr (std::is_same_v<Params, LinearElasticParams>) {
          return kLinearElasticVariables;
        } else if constexpr (std::is_same_v<Params, MohrCoulombParams>) {
          return kMohrCoulombVariables;
        } else {
          return kSanisandVariables;
        }
      },
      model);
}

std::optional<double> state_variable(const MaterialState& state, std::string_view name) {
  return std::visit(
      [&](const auto& s) -> std::optional<double> {
        using State = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<State, LinearElasticState>) {
          return common_variable(s.stress, s.void_ratio, name);
        } else if constexpr (std::is_same_v<State, MohrCoulombState>) {
          if (name == "plastic_multiplier") return s.plastic_multiplier;
          return common_variable(s.stress, s.void_ratio, name);
        } else {
          return sanisand_variable(s, name);
        }
      },
      state);
}

std::optional<double> state_variable(const MaterialModel& model, const MaterialState& state,
                                     std::string_view name) {
  if (name == "psi") {
    if (const auto* params = std::get_if<SanisandParams>(&model)) {
      const auto& s = state_of<SanisandParams>(state);
      return state_parameter(*params, s.void_ratio, tensor::mean(s.stress));
    }
    return std::nullopt;
  }
  return state_variable(state, name);
}

namespace {
std::string components(const Sym3& a) {
  const Voigt6 v = tensor::to_voigt_stress(a);
  return fmt::format("[{:.17g}, {:.17g}, {:.17g}, {:.17g}, {:.17g}, {:.17g}]", v(0), v(1), v(2),
                     v(3), v(4), v(5));
}
}  // namespace

std::string describe(const MaterialState& state) {
  return std::visit(
      [](const auto& s) -> std::string {
        using State = std::decay_t<decltype(s)>;
        std::string out = fmt::format("stress (xx,yy,zz,xy,yz,xz) Pa = {}, e = {:.17g}",
                                      components(s.stress), s.void_ratio);
        if constexpr (std::is_same_v<State, SanisandState>) {
          out += fmt::format(
              ", alpha = {}, alpha_in = {}, alpha_in_previous = {}, z = {}, p_in = {:.17g}, "
              "eq_plastic_strain = {:.17g}, l = {:.17g}",
              components(s.alpha), components(s.alpha_in), components(s.alpha_in_previous),
              components(s.fabric), s.p_in, s.eq_plastic_strain, s.liquefaction_factor);
        } else if constexpr (std::is_same_v<State, MohrCoulombState>) {
          out += fmt::format(", plastic_multiplier = {:.17g}", s.plastic_multiplier);
        }
        return out;
      },
      state);
}

std::optional<double> yield_function_ratio(const MaterialModel& model, const MaterialState& state) {
  return std::visit(
      [&](const auto& params) -> std::optional<double> {
        using Params = std::decay_t<decltype(params)>;
        if constexpr (std::is_same_v<Params, LinearElasticParams>) {
          return std::nullopt;
        } else if constexpr (std::is_same_v<Params, MohrCoulombParams>) {
          const auto& s = state_of<Params>(state);
          const double scale = std::max({std::abs(tensor::mean(s.stress)), params.cohesion, 1.0});
          return mohr_coulomb_yield(params, s.stress) / scale;
        } else {
          const auto& s = state_of<Params>(state);
          return yield_function(params, s.stress, s.alpha) / tensor::mean(s.stress);
        }
      },
      model);
}

MaterialUpdate drift_correct(const MaterialModel& model, const MaterialState& state,
                             const IntegrationOptions& options) {
  return std::visit(
      [&](const auto& params) -> MaterialUpdate {
        using Params = std::decay_t<decltype(params)>;
        if constexpr (std::is_same_v<Params, LinearElasticParams>) {
          return {state, {}, Mat6::Zero()};
        } else if constexpr (std::is_same_v<Params, MohrCoulombParams>) {
          // A zero strain increment is a pure return to the surface.
          auto result = material::update(params, state_of<Params>(state), Sym3::Zero(), options);
          return {result.state, result.info, result.tangent};
        } else {
          auto result = material::drift_correct(params, state_of<Params>(state), options);
          return {result.state, result.info, result.tangent};
        }
      },
      model);
}

}  // namespace liquefy::material
