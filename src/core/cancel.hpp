#pragma once
// Cooperative cancellation: SIGINT (Ctrl-C) or SIGTERM sets a flag that long loops poll
// between steps, so they can stop at a consistent state and leave valid partial output.
//
// Repeated signals. `timeout -s INT` signals the child and then its whole process group, so a
// run commonly receives the same signal twice within microseconds; an impatient user presses
// Ctrl-C twice. Neither may cost the finalisation (CSV files renamed, run.json rewritten), so
// repeats within kRepeatGraceSeconds of the first are ignored, and so are repeats while a
// Finalising section is open. A later repeat means "stop now": the process exits at once
// with kExitAbandoned after a one-line note on stderr (run.json then still says running).

namespace liquefy::cancel {

/// Seconds after the first signal during which repeats are taken as duplicates.
inline constexpr double kRepeatGraceSeconds = 3.0;
/// Exit code of a run stopped by a repeated signal before it could finalise its output.
inline constexpr int kExitAbandoned = 4;

/// Installs the SIGINT/SIGTERM handler (idempotent).
void install_signal_handler();
/// True once a cancellation was requested (by a signal or by request()).
bool requested();
/// Programmatic request, e.g. from tests.
void request();
/// Clears the flag (tests, or a driver that runs several jobs).
void reset();
/// Whether a late repeat exits the process (the CLI's "stop now", the default). An
/// embedding interpreter turns it off: exiting would take the user's whole session (a
/// Python kernel) with it, so there every repeat only asks again for the stop.
void set_exit_on_repeat(bool enabled);

/// While one is alive, repeated signals never stop the process (writing run.json, renaming
/// result files: milliseconds of work that decide whether the output is valid).
class Finalising {
 public:
  Finalising();
  ~Finalising();
  Finalising(const Finalising&) = delete;
  Finalising& operator=(const Finalising&) = delete;
};

}  // namespace liquefy::cancel
