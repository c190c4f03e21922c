#include "core/error.hpp"

#include <fmt/format.h>

#include <cmath>

namespace liquefy {

Error::Error(ErrorKind kind, std::string message, ErrorContext context)
    : std::runtime_error(format(message, context)),
      kind_(kind),
      message_(std::move(message)),
      context_(std::move(context)) {}

std::string Error::format(const std::string& message, const ErrorContext& c) {
  std::string out;
  if (!c.file.empty()) {
    out += c.file;
    if (c.line > 0) out += fmt::format(":{}:{}", c.line, c.column);
    out += ": ";
  }
  if (!c.key.empty()) {
    out += fmt::format("key '{}'", c.key);
    if (!c.value.empty()) out += fmt::format(" = {}", c.value);
    out += ": ";
  }
  out += message;
  if (!c.allowed.empty()) out += fmt::format(" (allowed: {})", c.allowed);
  return out;
}

Error Error::with_context(const ErrorContext& outer) const {
  ErrorContext merged = context_;
  if (merged.file.empty()) merged.file = outer.file;
  if (merged.line == 0) {
    merged.line = outer.line;
    merged.column = outer.column;
  }
  if (merged.key.empty()) merged.key = outer.key;
  if (merged.value.empty()) merged.value = outer.value;
  if (merged.allowed.empty()) merged.allowed = outer.allowed;
  return {kind_, message_, merged};
}

int exit_code(ErrorKind kind) {
  return kind == ErrorKind::input ? 2 : 1;
}

std::string describe_range(double min, double max, bool min_open, bool max_open) {
  const bool has_min = std::isfinite(min);
  const bool has_max = std::isfinite(max);
  if (has_min && has_max) {
    return fmt::format("{}{}, {}{}", min_open ? "(" : "[", min, max, max_open ? ")" : "]");
  }
  if (has_min) return fmt::format("{} {}", min_open ? ">" : ">=", min);
  if (has_max) return fmt::format("{} {}", max_open ? "<" : "<=", max);
  return "any number";
}

}  // namespace liquefy
