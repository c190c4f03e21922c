#pragma once
// Sweeps: the cartesian product of the [sweep] keys, one member per combination, each member
// the base case with `--set key=value` overrides, run in parallel on a thread pool. Members
// are independent and written to their own folders, so results do not depend on the number
// of threads.

#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "io/case_file.hpp"
#include "lab/output.hpp"

namespace liquefy::lab {

struct SweepAxis {
  std::string key;                  ///< dotted case key, e.g. "stage.0.csr"
  std::vector<std::string> values;  ///< TOML literals, e.g. "0.174", "true", "\"toyoura\""
};

/// The [sweep] table in file order; empty without one. Each value must be a non-empty array
/// of numbers, booleans or strings (input error naming the key otherwise).
std::vector<SweepAxis> read_sweep(io::CaseFile& file);

/// The axes of any sweep table (the case's [sweep], a calibration target's `sweep`): keys
/// in file order from `reader` (its error contexts), values from `raw`, the same table as
/// parsed TOML (null: no values). `what` names the table in messages, e.g. "[sweep]".
std::vector<SweepAxis> read_sweep_axes(io::TableReader& reader, const toml::table* raw,
                                       std::string_view what);

/// A TOML value as the `--set` text that reproduces it ("0.174", "true", "\"toyoura\"");
/// empty for arrays, tables and dates.
std::string sweep_literal(const toml::node& node);

/// Overrides of each member, first axis varying slowest.
std::vector<std::vector<std::string>> sweep_members(const std::vector<SweepAxis>& axes);

/// One member as read: the base case with its overrides, validated.
struct SweepMemberCase {
  std::vector<std::string> overrides;
  LabCase lab_case;
  std::string resolved_case_json;  ///< the member's own resolved case, for its run.json
  std::vector<std::string> warnings;
};

/// Reads every member of the sweep (input errors up front, naming the member). Each [sweep]
/// key must be a key the member's case reads (`stage.0.csr`, `material.sf`), else an input
/// error at the [sweep] entry with a "did you mean": a key nothing reads would run identical
/// members labelled as different.
std::vector<SweepMemberCase> read_sweep_members(io::CaseFile& base,
                                                const std::vector<SweepAxis>& axes);

struct SweepMember {
  std::vector<std::string> overrides;
  std::string folder;  ///< "member-03"
  std::string model_label;
  std::map<std::string, double> quantities;
  bool started = false;
  bool done = false;
  bool cancelled = false;
  std::string error;
  std::vector<std::string> warnings;
  /// "ok", "failed", "interrupted" or "not_run" (the sweep was interrupted first).
  const char* status() const;
};

struct SweepOptions {
  unsigned threads = 0;  ///< 0: hardware concurrency (or LIQUEFY_THREADS)
  bool quiet = true;
};

/// Reads every member (read_sweep_members), runs them, writes `sweep.csv` in `out_dir` and
/// returns the members in order. Member failures are recorded (the sweep goes on);
/// cancellation stops members between steps, and members that never started are not run.
/// sweep.csv carries metrics only for completed members: an interrupted or unstarted
/// member's cells are empty, never a partial count.
std::vector<SweepMember> run_sweep(io::CaseFile& base, const std::vector<SweepAxis>& axes,
                                   const std::filesystem::path& out_dir,
                                   const SweepOptions& options);

/// Threads to use: options value, else LIQUEFY_THREADS, else hardware concurrency.
unsigned sweep_threads(unsigned requested);

/// The columns of sweep.csv after the swept keys, per stage K (docs/results.md).
const std::vector<io::ColumnDoc>& sweep_stage_column_docs();
/// sweep.csv's columns before the swept keys (member, folder, model) and after the stages'
/// metrics (status, error), as written.
const std::vector<io::ColumnDoc>& sweep_member_column_docs();
const std::vector<io::ColumnDoc>& sweep_status_column_docs();

}  // namespace liquefy::lab
