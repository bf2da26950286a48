#pragma once
// SIGINT and SIGTERM as a request to stop, for the long CLI jobs (fuse, scan, mesh): while an
// InterruptScope lives, the first signal is only noted, and the job polls interruptSignal()
// between frames, saves what it has and exits non-zero. A second signal, half a second or more after
// the first, ends the process at once (the default action); outputs written as one unit (io::Generation) are then left as they were.
namespace vklabel::util {

class InterruptScope {
 public:
  InterruptScope();   // installs the handlers, clears a signal noted before
  ~InterruptScope();  // restores the previous handlers
  InterruptScope(const InterruptScope&) = delete;
  InterruptScope& operator=(const InterruptScope&) = delete;
};

// The signal received since the innermost InterruptScope began (SIGINT, SIGTERM), 0 when none.
int interruptSignal();
// "SIGINT", "SIGTERM", or "signal N".
const char* signalName(int signal);

}  // namespace vklabel::util
