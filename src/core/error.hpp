#pragma once
// One error type for the whole toolkit. It carries where the problem is (file, line,
// column, key), what was found (value) and what is allowed, so every layer can add context
// without reformatting strings, and the CLI can map the kind to an exit code.

#include <stdexcept>
#include <string>

namespace liquefy {

enum class ErrorKind {
  input,      ///< bad case file, parameter, option or initial state: exit code 2
  io,         ///< cannot read or write a file
  numerical,  ///< a solver or material update failed
  internal,   ///< a broken invariant inside Liquefy
};

struct ErrorContext {
  std::string file;  ///< case file or output path
  int line = 0;      ///< 1-based, 0 when unknown
  int column = 0;
  std::string key;      ///< dotted key, e.g. "material.nu"
  std::string value;    ///< the offending value as written
  std::string allowed;  ///< what would have been accepted, e.g. "[0, 0.5)"
};

class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, std::string message, ErrorContext context = {});

  ErrorKind kind() const { return kind_; }
  const ErrorContext& context() const { return context_; }
  /// The message without the location prefix.
  const std::string& message() const { return message_; }

  /// A copy with missing context fields filled from `outer` (inner details win).
  Error with_context(const ErrorContext& outer) const;

 private:
  static std::string format(const std::string& message, const ErrorContext& context);

  ErrorKind kind_;
  std::string message_;
  ErrorContext context_;
};

inline Error input_error(std::string message, ErrorContext context = {}) {
  return {ErrorKind::input, std::move(message), std::move(context)};
}

/// Process exit code for an error kind: 2 for bad input, 1 otherwise.
int exit_code(ErrorKind kind);

/// "in [a, b)", "> 0", ... for messages; open/closed bounds spelled out.
std::string describe_range(double min, double max, bool min_open, bool max_open);

}  // namespace liquefy
