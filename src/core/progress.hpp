#pragma once
// Progress of a long run: percentage, rate and ETA. On a terminal it redraws one line; when
// stdout is not a terminal it prints a plain line at most every `plain_interval` seconds;
// with quiet it prints nothing. Cheap to call every step: it checks the clock sparsely.

#include <chrono>
#include <cstdio>
#include <string>

namespace liquefy {

struct ProgressOptions {
  bool quiet = false;
  /// Seconds between plain (non-terminal) lines.
  double plain_interval = 10.0;
  /// Seconds between terminal redraws.
  double terminal_interval = 0.2;
  /// Output stream; stdout by default. Tests pass a temporary file.
  std::FILE* stream = nullptr;
  /// Force terminal (true) or plain (false) mode; by default detected with isatty.
  int force_terminal = -1;
};

class Progress {
 public:
  /// `total` is in the caller's units (steps, seconds of simulated time, cycles...).
  Progress(std::string label, double total, std::string unit = "", ProgressOptions options = {});
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  /// Report that `done` units are complete (monotone). Prints when an interval has passed.
  void update(double done);
  /// Print the final line (idempotent; also called by the destructor).
  void finish(const std::string& status = "done");

  /// The line that would be printed now (for tests and logs).
  std::string line(double done) const;
  /// Estimated seconds remaining at `done`, or a negative value when unknown.
  double eta_seconds(double done) const;

 private:
  using Clock = std::chrono::steady_clock;
  double elapsed() const;

  std::string label_;
  double total_;
  std::string unit_;
  ProgressOptions options_;
  bool terminal_ = false;
  bool finished_ = false;
  double last_done_ = 0.0;
  double last_print_ = -1e300;
  unsigned long calls_ = 0;
  Clock::time_point start_;
};

/// "1h02m", "3m05s", "12.3s".
std::string format_duration(double seconds);

}  // namespace liquefy
