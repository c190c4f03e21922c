#pragma once
// Sweeps: the cartesian product of the [sweep] keys, one member per combination, each member
// the base case with `--set key=value` overrides, run in parallel on a thread pool. Members
// are independent and written to their own folders, so results do not depend on the number
// of threads.

#include <filesystem>
#include <map>
#include <string>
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

/// Overrides of each member, first axis varying slowest.
std::vector<std::vector<std::string>> sweep_members(const std::vector<SweepAxis>& axes);

struct SweepMember {
  std::vector<std::string> overrides;
  std::string folder;  ///< "member-03"
  std::string model_label;
  std::map<std::string, double> quantities;
  bool done = false;
  bool cancelled = false;
  std::string error;
};

struct SweepOptions {
  unsigned threads = 0;  ///< 0: hardware concurrency (or LIQUEFY_THREADS)
  bool quiet = true;
};

/// Reads every member (input errors up front, naming the member), runs them, writes
/// `sweep.csv` in `out_dir` and returns the members in order. Member failures are recorded
/// (the sweep goes on); cancellation stops members between steps.
std::vector<SweepMember> run_sweep(const io::CaseFile& base, const std::vector<SweepAxis>& axes,
                                   const std::filesystem::path& out_dir,
                                   const SweepOptions& options);

/// Threads to use: options value, else LIQUEFY_THREADS, else hardware concurrency.
unsigned sweep_threads(unsigned requested);

}  // namespace liquefy::lab
