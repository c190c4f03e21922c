// liquefy.Material: a material as a value (immutable parameters, copyable states, a pure update),
// read from keyword arguments through the case files' own [material]/[integration] reader.
#include <fmt/format.h>
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <toml++/toml.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>
#include <span>

#include "core/error.hpp"
#include "io/case_file.hpp"
#include "material/material.hpp"
#include "material/reader.hpp"
#include "material/registry.hpp"
#include "python/bindings.hpp"
#include "python/convert.hpp"

namespace liquefy::python {
namespace {

constexpr double kKpa = 1e3;

struct Material {
  material::MaterialModel model;
  material::IntegrationOptions options;
  std::string label;
  std::vector<std::string> warnings;
  std::string case_text;        ///< [material] and [integration] as read (for repr and pickling)
  material::MaterialSpec spec;  ///< the front door's record: every parameter as used
};

struct State {
  material::MaterialState state;
};

/// [material] (+ [integration]) TOML text → the model and options through the material
/// library's front door (material/reader.hpp): the keys, defaults, ranges and messages of a
/// case file's tables.
Material read_material_text(const std::string& text) {
  toml::table root;
  try {
    root = toml::parse(text, std::string_view{kDictCase});
  } catch (const toml::parse_error& e) {
    throw input_error(std::string(e.description()), {.file = kDictCase});
  }
  const toml::table* material = root["material"].as_table();
  if (material == nullptr) throw input_error("no [material] table", {.key = "material"});
  material::MaterialSpec spec =
      material::read_material(*material, root["integration"].as_table(), kDictCase);
  return {spec.model, spec.integration, spec.label, spec.warnings, text, spec};
}

/// A Voigt 6-vector (engineering shear) or a 3×3 tensor, as a tensor strain increment.
Sym3 strain_of(const py::array_t<double, py::array::c_style | py::array::forcecast>& a) {
  if (a.ndim() == 1 && a.shape(0) == 6) {
    Voigt6 v;
    for (int i = 0; i < 6; ++i) v(i) = a.at(i);
    return tensor::from_voigt_engineering_strain(v);
  }
  if (a.ndim() == 2 && a.shape(0) == 3 && a.shape(1) == 3) {
    Sym3 s;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) s(i, j) = a.at(i, j);
    if ((s - s.transpose()).cwiseAbs().maxCoeff() >
        1e-14 * std::max(1.0, s.cwiseAbs().maxCoeff())) {
      throw input_error("a strain tensor must be symmetric", {.key = "d_eps"});
    }
    return s;
  }
  throw input_error(
      "a strain increment is a Voigt 6-vector (xx, yy, zz, γ_xy, γ_yz, γ_xz) or a 3×3 tensor",
      {.key = "d_eps",
       .value = fmt::format("an array of shape ({})", a.ndim() == 1
                                                          ? fmt::format("{}", a.shape(0))
                                                          : fmt::format("{}, …", a.shape(0)))});
}

/// A Voigt 6-vector or 3×3 tensor of effective stress in kPa → Pa.
Sym3 stress_of(const py::array_t<double, py::array::c_style | py::array::forcecast>& a) {
  if (a.ndim() == 1 && a.shape(0) == 6) {
    Voigt6 v;
    for (int i = 0; i < 6; ++i) v(i) = a.at(i) * kKpa;
    return tensor::from_voigt_stress(v);
  }
  if (a.ndim() == 2 && a.shape(0) == 3 && a.shape(1) == 3) {
    Sym3 s;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) s(i, j) = a.at(i, j) * kKpa;
    return 0.5 * (s + s.transpose());
  }
  throw input_error("a stress is a Voigt 6-vector (xx, yy, zz, xy, yz, xz) or a 3×3 tensor, in kPa",
                    {.key = "sigma"});
}

py::array_t<double> voigt_kpa(const Sym3& stress) {
  const Voigt6 v = tensor::to_voigt_stress(stress);
  py::array_t<double> out(6);
  for (int i = 0; i < 6; ++i) out.mutable_at(i) = v(i) / kKpa;
  return out;
}

/// The output name and scale of a state variable: Pa variables in kPa with the unit in the
/// name ("p_kpa"), as in results files.
struct VariableOut {
  std::string requested;
  std::string name;
  std::string output;
  double scale = 1.0;
};

VariableOut variable_out(const material::MaterialModel& model, const std::string& requested) {
  std::string name = requested;
  if (name.size() > 4 && name.substr(name.size() - 4) == "_kpa")
    name = name.substr(0, name.size() - 4);
  std::vector<std::string> known;
  for (const auto& info : material::state_variables(model)) {
    known.emplace_back(info.name);
    if (info.name == name) {
      const bool pa = info.unit == "Pa";
      return {requested, name, pa ? name + "_kpa" : name, pa ? 1.0 / kKpa : 1.0};
    }
  }
  const std::string hint = io::closest_match(name, known);
  throw input_error(hint.empty() ? fmt::format("{} has no state variable '{}'",
                                               material::model_name(model), requested)
                                 : fmt::format("{} has no state variable '{}' (did you mean '{}'?)",
                                               material::model_name(model), requested, hint),
                    {.key = "variables",
                     .value = requested,
                     .allowed = fmt::format("{}", fmt::join(known, ", "))});
}

py::dict variables_of(const Material& m, const material::MaterialState& state) {
  py::dict out;
  for (const auto& info : material::state_variables(m.model)) {
    const VariableOut v = variable_out(m.model, std::string(info.name));
    out[py::str(v.output)] = material::state_variable(m.model, state, v.name)
                                 .value_or(std::numeric_limits<double>::quiet_NaN()) *
                             v.scale;
  }
  return out;
}

/// Every parameter as used (preset values, defaults, derived constants), in case-file units,
/// with its unit, bounds and meaning from the model's description.
py::list parameter_list(const Material& m) {
  std::string model = "sanisand";
  for (const auto& setting : m.spec.settings) {
    if (setting.key == "model") model = setting.value;
  }
  const material::ModelDescription* description = material::find_model_description(model);
  auto bound = [](double x) { return std::isfinite(x) ? py::cast(x) : py::none(); };
  py::list out;
  for (const auto& resolved : m.spec.resolved) {
    py::dict p;
    p["name"] = resolved.key;
    p["value"] = resolved.value;
    p["unit"] = resolved.unit;
    const material::ParameterInfo* info = description ? description->find(resolved.key) : nullptr;
    if (info != nullptr) {
      p["symbol"] = std::string(info->symbol);
      p["min"] = bound(info->physical.min);
      p["max"] = bound(info->physical.max);
      p["min_open"] = info->physical.min_open;
      p["max_open"] = info->physical.max_open;
      p["allowed"] = info->physical.describe();
      p["typical"] = info->typical.describe();
      p["meaning"] = std::string(info->meaning);
    }
    out.append(p);
  }
  return out;
}

py::dict settings_of(const Material& m) {
  py::dict out;
  for (const auto& setting : m.spec.settings) out[py::str(setting.key)] = setting.value;
  return out;
}

}  // namespace

void bind_material(py::module_& m) {
  py::class_<State>(m, "State")
      .def_property_readonly(
          "sigma", [](const State& s) { return voigt_kpa(material::stress(s.state)); },
          "effective stress [kPa], Voigt xx, yy, zz, xy, yz, xz, compression positive")
      .def_property_readonly("void_ratio",
                             [](const State& s) { return material::void_ratio(s.state); })
      .def("describe", [](const State& s) { return material::describe(s.state); })
      .def("__copy__", [](const State& s) { return s; })
      .def("__deepcopy__", [](const State& s, py::dict) { return s; });

  py::class_<Material>(m, "Material")
      .def(py::init(&read_material_text), py::arg("toml_text"))
      .def_readonly("label", &Material::label)
      .def_readonly("warnings", &Material::warnings)
      .def_readonly("case_text", &Material::case_text)
      .def_property_readonly(
          "model", [](const Material& mat) { return std::string(material::model_name(mat.model)); })
      .def_property_readonly("parameters", &parameter_list)
      .def_property_readonly("settings", &settings_of)
      .def_property_readonly(
          "record",
          [](const Material& mat) { return from_json(material::material_json(mat.spec).dump()); })
      .def_property_readonly(
          "state_variable_names",
          [](const Material& mat) {
            std::vector<std::string> names;
            for (const auto& info : material::state_variables(mat.model)) {
              names.push_back(variable_out(mat.model, std::string(info.name)).output);
            }
            return names;
          })
      .def(
          "initial_state",
          [](const Material& mat,
             const py::array_t<double, py::array::c_style | py::array::forcecast>& sigma,
             double void_ratio) {
            if (!(void_ratio > 0) || !std::isfinite(void_ratio)) {
              throw input_error(
                  "the void ratio must be positive",
                  {.key = "void_ratio", .value = fmt::format("{}", void_ratio), .allowed = "> 0"});
            }
            return State{material::initial_state(mat.model, stress_of(sigma), void_ratio)};
          },
          py::arg("sigma"), py::arg("void_ratio"))
      .def("variables",
           [](const Material& mat, const State& s) { return variables_of(mat, s.state); })
      .def(
          "update",
          [](const Material& mat, const State& s,
             const py::array_t<double, py::array::c_style | py::array::forcecast>& d_eps,
             bool tangent) {
            material::IntegrationOptions options = mat.options;
            options.tangent =
                tangent ? material::TangentKind::elastoplastic : material::TangentKind::none;
            const Sym3 increment = strain_of(d_eps);
            material::MaterialUpdate result;
            {
              py::gil_scoped_release release;
              result = material::update(mat.model, s.state, increment, options);
            }
            if (result.info.status == material::Status::failed) {
              throw Error(ErrorKind::numerical,
                          fmt::format("the material update failed (state at the start: {})",
                                      material::describe(s.state)));
            }
            py::object tangent_out = py::none();
            if (tangent) {
              Eigen::Matrix<double, 6, 6, Eigen::RowMajor> t = result.tangent / kKpa;
              tangent_out = py::cast(t);
            }
            py::dict info;
            info["status"] = result.info.status == material::Status::ok ? "ok" : "unreliable";
            info["substeps"] = result.info.substeps;
            info["plastic"] = result.info.plastic;
            return py::make_tuple(State{result.state}, voigt_kpa(material::stress(result.state)),
                                  tangent_out, info);
          },
          py::arg("state"), py::arg("d_eps"), py::arg("tangent") = true)
      .def(
          "drive",
          [](const Material& mat, const State& start,
             const py::array_t<double, py::array::c_style | py::array::forcecast>& increments,
             const std::vector<std::string>& requested, bool strict) {
            if (increments.ndim() != 2 || increments.shape(1) != 6) {
              throw input_error(
                  "a history is an (N, 6) array of strain increments (xx, yy, zz, γ_xy, γ_yz, "
                  "γ_xz)",
                  {.key = "increments"});
            }
            std::vector<VariableOut> outputs;
            for (const auto& name : requested) outputs.push_back(variable_out(mat.model, name));
            const auto n = static_cast<std::size_t>(increments.shape(0));
            const std::size_t k = outputs.size();
            py::array_t<double> stress({static_cast<py::ssize_t>(n), py::ssize_t{6}});
            py::array_t<double> variables(
                {static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(k)});
            py::array_t<int> substeps(static_cast<py::ssize_t>(n));
            const double* in = increments.data();
            double* sigma = stress.mutable_data();
            double* vars = variables.mutable_data();
            int* subs = substeps.mutable_data();
            std::size_t done = 0, unreliable = 0;
            std::string failure;
            material::MaterialState state = start.state;
            {
              py::gil_scoped_release release;
              // One dispatch on the model, then a typed loop: what a solver's own loop costs.
              std::visit(
                  [&](const auto& params) {
                    using Params = std::decay_t<decltype(params)>;
                    using TypedState = typename material::StateOf<Params>::type;
                    TypedState typed = std::get<TypedState>(state);
                    for (; done < n; ++done) {
                      const double* row = in + 6 * done;
                      const Sym3 d = tensor::from_components(row[0], row[1], row[2], 0.5 * row[3],
                                                             0.5 * row[4], 0.5 * row[5]);
                      auto result = material::update(params, typed, d, mat.options);
                      if (result.info.status == material::Status::failed) {
                        failure = fmt::format("increment {} failed (state at its start: {})", done,
                                              material::describe(material::MaterialState(typed)));
                        break;
                      }
                      if (result.info.status == material::Status::unreliable) ++unreliable;
                      typed = std::move(result.state);
                      const Sym3& s = typed.stress;
                      double* out = sigma + 6 * done;
                      out[0] = s(0, 0) / kKpa;
                      out[1] = s(1, 1) / kKpa;
                      out[2] = s(2, 2) / kKpa;
                      out[3] = s(0, 1) / kKpa;
                      out[4] = s(1, 2) / kKpa;
                      out[5] = s(0, 2) / kKpa;
                      subs[done] = result.info.substeps;
                      if (k > 0) {
                        const material::MaterialState as_variant(typed);
                        for (std::size_t j = 0; j < k; ++j) {
                          vars[k * done + j] =
                              material::state_variable(mat.model, as_variant, outputs[j].name)
                                  .value_or(std::numeric_limits<double>::quiet_NaN()) *
                              outputs[j].scale;
                        }
                      }
                    }
                    state = typed;
                  },
                  mat.model);
            }
            if (!failure.empty() && strict) throw Error(ErrorKind::numerical, failure);
            py::dict result;
            result["sigma"] = stress;
            py::dict named;
            for (std::size_t j = 0; j < k; ++j) {
              named[py::str(outputs[j].output)] =
                  variables[py::make_tuple(py::slice(0, static_cast<py::ssize_t>(done), 1), j)];
            }
            result["variables"] = named;
            result["substeps"] = substeps;
            result["done"] = done;
            result["unreliable"] = unreliable;
            result["failure"] = failure;
            result["state"] = State{state};
            return result;
          },
          py::arg("state"), py::arg("increments"), py::arg("variables"), py::arg("strict") = true);
}

}  // namespace liquefy::python
