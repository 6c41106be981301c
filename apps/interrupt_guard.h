#pragma once

namespace hytrack::app {

/// While alive, SIGINT and SIGTERM do not kill the process but are recorded, so that a long run
/// can stop cleanly and write what it computed (status `interrupted`). The handler is reset by
/// the first signal (SA_RESETHAND): a second Ctrl-C kills at once. With `Repeat::kKill` the
/// destructor restores the previous handlers. One guard at a time.
///
/// Under mpirun a second signal must not kill: the launcher forwards the user's signal and then
/// aborts the ranks still running with SIGTERM of its own (and SIGKILL after its timeout), which
/// would kill rank 0 while it writes the rows recorded so far. `Repeat::kRecord` keeps the
/// handler after the first signal, and after the guard too: a rank that has finished must not
/// die of a signal while it exits (its exit code is the job's).
class InterruptGuard {
 public:
  enum class Repeat {
    kKill,    ///< the first signal resets the handler: a second one kills (interactive use)
    kRecord,  ///< every signal is recorded (under mpirun)
  };
  explicit InterruptGuard(Repeat repeat = Repeat::kKill);
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

  /// The signal received (SIGINT, SIGTERM) since the guard was made, or 0.
  static int Received();
  /// The documented exit code of a run stopped by `signal`: 128 + signal (130 for SIGINT, 143
  /// for SIGTERM), as a shell reports a process killed by it.
  static int ExitCode(int signal) { return 128 + signal; }
  /// "SIGINT" or "SIGTERM", for messages.
  static const char* Name(int signal);
};

}  // namespace hytrack::app
