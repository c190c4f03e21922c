#include "python/convert.hpp"

#include <fmt/format.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <toml++/toml.h>

#include <cmath>
#include <sstream>
#include <variant>

#include "core/cancel.hpp"
#include "core/error.hpp"

namespace liquefy::python {
namespace {

Error type_error(const std::string& key, const std::string& what) {
  return input_error(fmt::format("{} cannot be a case value", what),
                     {.key = key,
                      .allowed = "a number, bool, string, list, or dict (a table); leave a key out "
                                 "for its default"});
}

std::string type_name(const py::handle& value) {
  return py::str(py::type::of(value).attr("__name__")).cast<std::string>();
}

bool is_mapping(const py::handle& value) {
  return py::isinstance<py::dict>(value) ||
         py::isinstance(value, py::module_::import("collections.abc").attr("Mapping"));
}

bool is_array(const py::handle& value) {
  return py::isinstance<py::array>(value) && py::reinterpret_borrow<py::array>(value).ndim() > 0;
}

bool is_sequence(const py::handle& value) {
  return py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value) || is_array(value);
}

void put(toml::table& table, const std::string& name, const py::handle& value,
         const std::string& key);

using Scalar = std::variant<bool, int64_t, double, std::string>;

/// A scalar's TOML value (numpy scalars included), or nullopt for a table or an array.
std::optional<Scalar> scalar(const py::handle& given, const std::string& key) {
  if (given.is_none()) throw type_error(key, "None");
  if (is_mapping(given) || is_sequence(given)) return std::nullopt;
  py::object value = py::reinterpret_borrow<py::object>(given);
  if (py::isinstance<py::array>(value) ||
      py::isinstance(value, py::module_::import("numpy").attr("generic"))) {
    value = value.attr("item")();  // numpy scalar or 0-d array → the Python scalar
  }
  if (py::isinstance<py::bool_>(value)) {
    return Scalar(value.cast<bool>());
  }
  if (py::isinstance<py::str>(value)) {
    return Scalar(value.cast<std::string>());
  }
  if (py::isinstance(value, py::module_::import("os").attr("PathLike"))) {
    const std::string path = py::str(py::module_::import("os").attr("fspath")(value));
    return Scalar(path);
  }
  if (py::isinstance<py::int_>(value)) {
    return Scalar(value.cast<int64_t>());
  }
  if (py::isinstance<py::float_>(value)) {
    return Scalar(value.cast<double>());
  }
  throw type_error(key, fmt::format("a {}", type_name(value)));
}

toml::table table_of(const py::handle& mapping, const std::string& prefix) {
  toml::table table;
  const py::dict entries(py::reinterpret_borrow<py::object>(mapping));
  for (const auto& item : entries) {
    if (!py::isinstance<py::str>(item.first)) {
      throw input_error(
          fmt::format("case keys are strings, not {}", type_name(item.first)),
          {.key = prefix.empty() ? py::str(item.first).cast<std::string>()
                                 : prefix + "." + py::str(item.first).cast<std::string>()});
    }
    const std::string name = item.first.cast<std::string>();
    put(table, name, item.second, prefix.empty() ? name : prefix + "." + name);
  }
  return table;
}

toml::array array_of(const py::handle& sequence, const std::string& key) {
  py::handle items = sequence;
  py::object converted;
  if (!py::isinstance<py::list>(sequence) && !py::isinstance<py::tuple>(sequence)) {
    converted = sequence.attr("tolist")();
    items = converted;
  }
  toml::array array;
  std::size_t index = 0;
  for (const auto& element : items) {
    const std::string element_key = fmt::format("{}.{}", key, index++);
    if (auto node = scalar(element, element_key)) {
      std::visit([&array](auto&& v) { array.push_back(std::move(v)); }, std::move(*node));
    } else if (is_mapping(element)) {
      array.push_back(table_of(element, element_key));
    } else {
      array.push_back(array_of(element, element_key));
    }
  }
  return array;
}

void put(toml::table& table, const std::string& name, const py::handle& value,
         const std::string& key) {
  if (auto node = scalar(value, key)) {
    std::visit([&](auto&& v) { table.insert_or_assign(name, std::move(v)); }, std::move(*node));
  } else if (is_mapping(value)) {
    table.insert_or_assign(name, table_of(value, key));
  } else {
    table.insert_or_assign(name, array_of(value, key));
  }
}

/// The message of an error without a location that only exists in generated TOML text.
std::string message_of(const Error& e) {
  const ErrorContext& c = e.context();
  if (c.file != kDictCase) return e.what();
  std::string out;
  if (!c.key.empty()) {
    out += fmt::format("key '{}'", c.key);
    if (!c.value.empty()) out += fmt::format(" = {}", c.value);
    out += ": ";
  }
  out += e.message();
  if (!c.allowed.empty()) out += fmt::format(" (allowed: {})", c.allowed);
  return out;
}

extern "C" void on_interrupt(int) {
  cancel::request();
}

}  // namespace

std::string toml_text(const py::handle& mapping) {
  if (!is_mapping(mapping)) {
    throw input_error(
        fmt::format("a case is a dict (or a case file's path), not a {}", type_name(mapping)));
  }
  std::ostringstream text;
  text << toml::toml_formatter(table_of(mapping, ""));
  return text.str();
}

std::string toml_literal(const py::handle& value, const std::string& key) {
  auto node = scalar(value, key);
  if (!node) {
    throw input_error("a swept or overridden value is a number, bool or string",
                      {.key = key, .allowed = "numbers, booleans or strings"});
  }
  // Numbers as the sweep reader writes them (shortest round-trip text: "0.174", not
  // "0.17399999999999999"), so members' overrides read the same from Python and from files.
  return std::visit(
      [](const auto& v) -> std::string {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, bool>) {
          return v ? "true" : "false";
        } else if constexpr (std::is_same_v<T, std::string>) {
          std::ostringstream text;
          text << toml::toml_formatter(toml::value<std::string>(v));
          return text.str();
        } else {
          return fmt::format("{}", v);
        }
      },
      *node);
}

void register_errors(py::module_& module) {
  (void)module;
  py::register_exception_translator([](std::exception_ptr pointer) {
    try {
      if (pointer) std::rethrow_exception(pointer);
    } catch (const Error& e) {
      const py::module_ errors = py::module_::import("liquefy.errors");
      const char* name = "LiquefyError";
      if (e.kind() == ErrorKind::input) name = "InputError";
      if (e.kind() == ErrorKind::numerical) name = "NumericalError";
      if (e.kind() == ErrorKind::io) name = "LiquefyIOError";
      const ErrorContext& c = e.context();
      const py::object type = errors.attr(name);
      const py::object instance =
          type(message_of(e), py::arg("key") = c.key, py::arg("value") = c.value,
               py::arg("allowed") = c.allowed,
               py::arg("file") = c.file == kDictCase ? std::string() : c.file,
               py::arg("line") = c.line, py::arg("detail") = e.message());
      PyErr_SetObject(type.ptr(), instance.ptr());
    }
  });
}

InterruptScope::InterruptScope() {
  // Only the main thread receives Python's signals; elsewhere Python's handling stays as is.
  const py::object threading = py::module_::import("threading");
  active_ = threading.attr("current_thread")().is(threading.attr("main_thread")());
  cancel::reset();
  // A late second Ctrl-C must not exit the interpreter (the CLI's "stop now").
  cancel::set_exit_on_repeat(false);
  if (!active_) return;
  sigaction(SIGINT, nullptr, &previous_int_);
  sigaction(SIGTERM, nullptr, &previous_term_);
  reinstall();
}

void InterruptScope::reinstall() {
  if (!active_) return;
  struct sigaction action {};
  action.sa_handler = on_interrupt;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

InterruptScope::~InterruptScope() {
  cancel::set_exit_on_repeat(true);
  if (!active_) return;
  sigaction(SIGINT, &previous_int_, nullptr);
  sigaction(SIGTERM, &previous_term_, nullptr);
}

bool InterruptScope::interrupted() {
  const bool requested = cancel::requested();
  cancel::reset();
  return requested;
}

py::object from_json(const std::string& text) {
  return py::module_::import("json").attr("loads")(text);
}

}  // namespace liquefy::python
