#pragma once
// Cooperative cancellation: SIGINT (Ctrl-C) sets a flag that long loops poll between steps,
// so they can stop at a consistent state and leave valid partial output.

namespace liquefy::cancel {

/// Installs the SIGINT/SIGTERM handler (idempotent). A second Ctrl-C while a cancellation is
/// pending restores the default action, so a stuck run can still be killed.
void install_signal_handler();
/// True once a cancellation was requested (by a signal or by request()).
bool requested();
/// Programmatic request, e.g. from tests.
void request();
/// Clears the flag (tests, or a driver that runs several jobs).
void reset();

}  // namespace liquefy::cancel
