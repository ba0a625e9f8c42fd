#pragma once
// Clean interruption of long runs (Ctrl-C, `kill`): a SIGINT/SIGTERM handler that only sets
// an atomic flag, and the query that long loops poll (the simulator checks it once per step,
// simulator.hpp). The handler does nothing else, so it is async-signal-safe; the loop
// that sees the flag stops at its next step and its caller decides what to keep.
//
// The handler is installed with SA_RESETHAND: the first signal asks for a clean stop, a
// second one gets the default action (terminate at once) for a loop that does not poll.
//
// Library code never installs handlers on its own: the program does, for the commands that
// run long (the CLI's `simulate`), with an InterruptScope that restores the previous
// handlers when it ends.

#include <signal.h>

namespace atshift {

/// True once SIGINT or SIGTERM has arrived since the handlers were installed (or
/// requestInterrupt() was called). Cheap: one relaxed atomic load.
bool interruptRequested();

/// The signal that asked for the stop (SIGINT, SIGTERM), 0 for none or for requestInterrupt().
int interruptSignal();

/// Sets the flag as the handler would (for tests and for callers with their own triggers).
void requestInterrupt();

/// Clears the flag (tests; a program that handles one interrupt and carries on).
void clearInterrupt();

/// Installs the SIGINT and SIGTERM handlers and clears the flag; restores the previous
/// handlers on destruction. Not nestable across threads; one scope at a time.
class InterruptScope {
 public:
  InterruptScope();
  ~InterruptScope();
  InterruptScope(const InterruptScope&) = delete;
  InterruptScope& operator=(const InterruptScope&) = delete;

 private:
  struct sigaction previous_int_{}, previous_term_{};
};

}  // namespace atshift
