#include "core/progress.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>

namespace liquefy {

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  if (seconds < 60) return fmt::format("{:.1f}s", seconds);
  const auto total = static_cast<long>(std::lround(seconds));
  if (total < 3600) return fmt::format("{}m{:02d}s", total / 60, total % 60);
  return fmt::format("{}h{:02d}m", total / 3600, (total % 3600) / 60);
}

Progress::Progress(std::string label, double total, std::string unit, ProgressOptions options)
    : label_(std::move(label)),
      total_(total),
      unit_(std::move(unit)),
      options_(options),
      start_(Clock::now()) {
  if (options_.stream == nullptr) options_.stream = stdout;
  terminal_ = options_.force_terminal >= 0 ? options_.force_terminal == 1
                                           : isatty(fileno(options_.stream)) == 1;
}

Progress::~Progress() {
  finish();
}

double Progress::elapsed() const {
  return std::chrono::duration<double>(Clock::now() - start_).count();
}

double Progress::eta_seconds(double done) const {
  const double t = elapsed();
  if (done <= 0 || total_ <= 0 || t <= 0) return -1.0;
  return std::max(0.0, t * (total_ - done) / done);
}

std::string Progress::line(double done) const {
  const double t = elapsed();
  const double fraction = total_ > 0 ? std::clamp(done / total_, 0.0, 1.0) : 0.0;
  const double rate = t > 0 ? done / t : 0.0;
  return fmt::format("{}: {:5.1f}% ({:.4g}/{:.4g}{}{}) {:.3g}{}/s, elapsed {}, ETA {}", label_,
                     100.0 * fraction, done, total_, unit_.empty() ? "" : " ", unit_, rate,
                     unit_.empty() ? "" : " " + unit_, format_duration(t),
                     format_duration(eta_seconds(done)));
}

void Progress::update(double done) {
  last_done_ = done;
  if (options_.quiet || finished_) return;
  // Reading the clock every call would cost more than a material update; sample it.
  if ((++calls_ & 63U) != 1U) return;
  const double t = elapsed();
  const double interval = terminal_ ? options_.terminal_interval : options_.plain_interval;
  if (t - last_print_ < interval) return;
  last_print_ = t;
  if (terminal_) {
    std::fprintf(options_.stream, "\r\033[K%s", line(done).c_str());
  } else {
    std::fprintf(options_.stream, "%s\n", line(done).c_str());
  }
  std::fflush(options_.stream);
}

void Progress::finish(const std::string& status) {
  if (finished_) return;
  finished_ = true;
  if (options_.quiet) return;
  std::fprintf(options_.stream, "%s%s [%s]\n", terminal_ ? "\r\033[K" : "",
               line(last_done_).c_str(), status.c_str());
  std::fflush(options_.stream);
}

}  // namespace liquefy
