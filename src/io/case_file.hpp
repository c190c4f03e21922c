#pragma once
// Case files: TOML (toml++) read through a validating reader. Every module reads the keys it
// knows; finish() then reports the keys it did not know (with a "did you mean") and all
// missing required keys together. Values read (including defaults) are recorded, so the
// fully resolved case can be written to run.json.
//
// Typos come first: a table whose reader declares its keys up front (expect_keys) reports an
// unknown key before any value of it is looked at, and CaseFile::likely_typo() finds, after
// any other input error, an unread key one edit away from a key a reader looked for in vain
// ("csrr" when "csr" was asked for and absent), which the runner reports instead.
//
// Every number is checked finite and inside its Range when read; values that are legal but
// physically suspicious are reported with warn() and end up in the run's summary and run.json.
//
// Usage:
//   io::CaseFile file = io::CaseFile::load("case.toml", {"material.x=5"});
//   io::TableReader root = file.root();
//   io::TableReader mat = root.table("material");          // required sub-table
//   mat.expect_keys({"preset", "nu", "e0"});               // typos reported now
//   double nu = mat.real("nu", io::Range::half_open(0, 0.5), 0.3);   // default 0.3
//   std::string preset = mat.choice("preset", {"ottawa-f65", "toyoura"});
//   if (nu > 0.45) mat.warn("nu", "nearly incompressible");
//   mat.finish();  root.finish();                            // throws input errors

#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/error.hpp"

namespace toml {
inline namespace v3 {
class table;
class node;
}  // namespace v3
}  // namespace toml

namespace liquefy::io {

/// Allowed interval of a number; open/closed bounds; printed in messages via describe().
/// Only finite numbers are inside a Range (inf and nan are rejected by every read), unless
/// or_infinite() admits +inf as a value that means "off" (a tolerance with no bound).
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false;
  bool max_open = false;
  bool infinity_allowed = false;

  /// This range plus +inf ("inf" in the file: no bound).
  Range or_infinite() const {
    Range r = *this;
    r.infinity_allowed = true;
    return r;
  }

  static Range any() { return {}; }
  static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
  static Range non_negative() {
    return {0.0, std::numeric_limits<double>::infinity(), false, false};
  }
  static Range closed(double lo, double hi) { return {lo, hi, false, false}; }
  static Range open(double lo, double hi) { return {lo, hi, true, true}; }
  static Range half_open(double lo, double hi) { return {lo, hi, false, true}; }  ///< [lo, hi)
  static Range at_least(double lo) {
    return {lo, std::numeric_limits<double>::infinity(), false, false};
  }
  /// Finite and within the bounds.
  bool contains(double x) const;
  std::string describe() const;
};

class CaseFile;

/// A view of one TOML table of a case file, with the dotted path of the table ("stage.0").
/// Readers are cheap to copy; they share the case file's bookkeeping.
class TableReader {
 public:
  /// Required number (integers in the file are accepted as reals). Missing: recorded, NaN
  /// returned, error raised by finish(). Wrong type or out of range: throws immediately.
  double real(const std::string& key, const Range& range);
  /// Optional number with a default (the default is recorded as resolved).
  double real(const std::string& key, const Range& range, double default_value);
  std::optional<double> optional_real(const std::string& key, const Range& range);

  long long integer(const std::string& key, long long min, long long max);
  long long integer(const std::string& key, long long min, long long max, long long default_value);

  bool boolean(const std::string& key);
  bool boolean(const std::string& key, bool default_value);

  std::string string(const std::string& key);
  std::string string(const std::string& key, const std::string& default_value);
  /// A string that must be one of `allowed` (unknown → error with "did you mean"). A missing
  /// required choice throws at once (callers branch on it, so there is no safe placeholder).
  std::string choice(const std::string& key, const std::vector<std::string>& allowed);
  std::string choice(const std::string& key, const std::vector<std::string>& allowed,
                     const std::string& default_value);

  std::vector<double> reals(const std::string& key, const Range& range);  ///< required array
  std::vector<double> reals(const std::string& key, const Range& range,
                            const std::vector<double>& default_value);

  /// Optional array of strings with a default (e.g. the columns of a table to use).
  std::vector<std::string> strings(const std::string& key,
                                   const std::vector<std::string>& default_value);

  /// Path relative to the case file's folder (absolute paths kept).
  std::filesystem::path path(const std::string& key);

  /// Whether the key is present. The key becomes a "did you mean" candidate (a reader that
  /// asks has("csr") knows the key), but is not thereby accepted by finish().
  bool has(const std::string& key) const;
  /// Declares every key this table may hold, in any of its variants (sub-tables included).
  /// Any other key present is an unknown-key error at once, with a "did you mean", before a
  /// value of the table is read. finish() still rejects declared keys nobody read (a key
  /// that belongs to another variant, e.g. `csr` in a triaxial stage).
  void expect_keys(const std::vector<std::string>& keys);
  /// Required / optional sub-table.
  TableReader table(const std::string& key);
  std::optional<TableReader> optional_table(const std::string& key);
  /// Array of tables ([[stage]]); empty when absent; `required` makes absence an error.
  std::vector<TableReader> tables(const std::string& key, bool required = false);

  /// Marks every key of this table as known without reading it (e.g. a [sweep] handled
  /// elsewhere, or free-form parameter overrides read by name later).
  void accept_all();
  /// Keys present in this table (file order).
  std::vector<std::string> keys() const;

  /// Throws one input error listing every missing required key, or the first unknown key
  /// with a "did you mean" suggestion among the keys this reader asked for.
  void finish();

  /// A legal but physically suspicious value: recorded (with file, line, key and value) in
  /// CaseFile::warnings(), which the runner prints and writes to run.json. Repeats are kept once.
  void warn(const std::string& key, const std::string& message);
  /// Warns when `value` (already read from `key`) lies outside `usual`: "outside the usual
  /// range [a, b]: <why>".
  void warn_outside(const std::string& key, double value, const Range& usual,
                    const std::string& why);

  /// Input error at `key` of this table (file, line, column, value), for a reader's own
  /// checks: `throw table.error("csr", "must be below ...", "(0, 1]")`.
  Error error(const std::string& key, const std::string& message,
              const std::string& allowed = {}) const;

  /// Dotted path of this table ("" for the root).
  const std::string& table_path() const { return path_; }
  /// Context (file, line, column, key) for a key of this table, for callers' own errors.
  ErrorContext context(const std::string& key) const;

 private:
  friend class CaseFile;
  struct Shared;
  TableReader(std::shared_ptr<Shared> shared, const toml::table* table, std::string path);

  const toml::node* find(const std::string& key);
  std::string full_key(const std::string& key) const;
  void record(const std::string& key);
  /// Throws the first key of this table outside expect_keys() (no-op when none declared).
  void check_declared() const;

  std::shared_ptr<Shared> shared_;
  const toml::table* table_;
  std::string path_;
};

class CaseFile {
 public:
  /// Parses the file and applies `--set key=value` overrides (dotted keys; `stage.0.csr`
  /// addresses the first [[stage]]). Parse errors and bad overrides are input errors
  /// naming the file, line and column.
  static CaseFile load(const std::filesystem::path& file,
                       const std::vector<std::string>& overrides);
  /// Same from text (tests); `name` is used in messages.
  static CaseFile parse(const std::string& text, const std::string& name,
                        const std::vector<std::string>& overrides);

  TableReader root();
  const std::filesystem::path& file() const;
  /// Case name: the file stem.
  std::string name() const;
  /// The whole case as it was read, defaults filled in for the keys readers asked for, as
  /// JSON text (for run.json).
  std::string resolved_json() const;
  /// The case (with overrides applied) as TOML text, for copying next to results.
  std::string toml_text() const;

  /// After an input error while reading: an unread key of an opened table that is one typo
  /// away from a key a reader looked for and did not find ("csrr" for "csr", "[intial]" for
  /// "[initial]"), as the unknown-key error to report instead; nullopt when there is none.
  std::optional<Error> likely_typo() const;

  /// Whether some reader asked for this dotted key ("stage.0.csr", "material.sf"), present
  /// in the file or not (a default counts): what a sweep or an override may set.
  bool was_read(const std::string& dotted_key) const;
  /// Whether a reader knows this dotted key: read it, asked has() for it or declared it with
  /// expect_keys (it may read it when present).
  bool is_known(const std::string& dotted_key) const;
  /// Every dotted key readers asked for, in reading order.
  std::vector<std::string> read_keys() const;
  /// The dotted key among read_keys() a misspelt or incomplete key most likely means: the
  /// same last segment ("csr" -> "stage.0.csr"), else the closest spelling; "" when none.
  std::string suggest_read_key(const std::string& dotted_key) const;

  /// Warnings readers recorded with TableReader::warn, in order.
  const std::vector<std::string>& warnings() const;
  /// A warning already worded by its reader ("material.h0 = 9 is outside ..."); repeats kept once.
  void add_warning(const std::string& text);
  /// Called with each new warning as it is recorded (the runner prints them at once).
  void on_warning(std::function<void(const std::string&)> sink);

 private:
  explicit CaseFile(std::shared_ptr<TableReader::Shared> shared);
  std::shared_ptr<TableReader::Shared> shared_;
};

/// Closest candidate by edit distance, or "" when none is close (for "did you mean").
std::string closest_match(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace liquefy::io
