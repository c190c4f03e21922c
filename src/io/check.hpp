#pragma once
// [[check]] entries of a case file (MTest style: the example carries its own verification).
// The runner reads them before the solver runs, so a malformed check is an input error up
// front, and evaluates them afterwards against the run's scalar results and result CSVs.
//
//   [[check]]                       # scalar range
//   name = "liquefies in 5 to 15 cycles"
//   quantity = "stage.0.cycles_to_gamma_sa_3pct"
//   min = 5
//   max = 15
//
//   [[check]]                       # scalar closeness: |a - value| <= abs_tol + rel_tol |value|
//   name = "initial mean stress"
//   quantity = "initial.p_kpa"
//   value = 100.0
//   rel_tol = 1e-6
//
//   [[check]]                       # curve against reference columns
//   name = "first loading matches the reference"
//   kind = "curve"
//   results = "results.csv"         # in the run's output folder (default)
//   x = "gamma"
//   y = "tau_kpa"
//   reference = "reference/ref.csv" # relative to the case file, same column names
//   rel_tol = 0.05                  # of the max |y| of the reference
//   x_max = 0.01                    # optional: compare only up to here (first reversal)
//   full_only = true                # optional: skipped in reduced runs

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "io/case_file.hpp"

namespace liquefy::io {

enum class CheckKind { scalar, curve };

struct CheckSpec {
  std::string name;
  CheckKind kind = CheckKind::scalar;
  bool full_only = false;
  // scalar
  std::string quantity;
  std::optional<double> min, max;
  std::optional<double> value, rel_tol, abs_tol;
  // curve (rel_tol above is the tolerance relative to the max |y| of the reference)
  std::string results = "results.csv";
  std::string x, y;
  std::filesystem::path reference;
  std::optional<double> x_max;
  /// Where `quantity` is written, for input errors found after reading.
  ErrorContext quantity_context;
};

struct CheckOutcome {
  std::string name;
  bool passed = false;
  bool skipped = false;            ///< full_only in a reduced run: neither passed nor failed
  std::string detail;              ///< measured vs expected, or why it could not be evaluated
  std::optional<double> measured;  ///< the quantity, or the curve's max relative deviation
};

/// Reads every [[check]] of `root` (marking them known to root.finish()); input errors name
/// the check's key ("check.1.rel_tol"). Reference files must exist.
std::vector<CheckSpec> read_checks(TableReader& root);

/// Input error for the first scalar check whose quantity is none of `names` (the quantities
/// the command can report; a segment `<n>` matches any index), with a "did you mean" and
/// the available names.
void check_quantities_exist(const std::vector<CheckSpec>& checks,
                            const std::vector<std::string>& names);
/// Whether `quantity` is one of `names` (`<n>` segments match any non-negative integer).
bool quantity_matches(const std::string& quantity, const std::string& name);

/// Evaluates each check; never throws for a run's own shortcomings (absent quantity, missing
/// results file, too short a curve): those are failed outcomes with a detail.
std::vector<CheckOutcome> evaluate(const std::vector<CheckSpec>& checks,
                                   const std::map<std::string, double>& quantities,
                                   const std::filesystem::path& out_dir, bool reduced);

/// {"passed": n, "failed": n, "skipped": n, "checks": [{name, passed, skipped, detail, measured}]}
std::string checks_json(const std::vector<CheckOutcome>& outcomes);
int count_passed(const std::vector<CheckOutcome>& outcomes);
int count_failed(const std::vector<CheckOutcome>& outcomes);

/// A numeric CSV file: header of column names, then rows. Blank lines and lines starting with
/// '#' are skipped; "nan"/"inf" parse. Bad input is an input error naming file and line.
struct CsvColumns {
  std::vector<std::string> names;  ///< header order
  std::map<std::string, std::vector<double>> columns;
  std::size_t rows() const { return columns.empty() ? 0 : columns.begin()->second.size(); }
  /// The column, or an input error listing the available names.
  const std::vector<double>& at(const std::string& name) const;
  std::filesystem::path file;
};
CsvColumns read_csv(const std::filesystem::path& path);

}  // namespace liquefy::io
