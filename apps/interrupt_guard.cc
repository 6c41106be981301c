#include "interrupt_guard.h"

#include <csignal>

namespace hytrack::app {
namespace {

volatile std::sig_atomic_t g_received = 0;
bool g_keep = false;  // Repeat::kRecord: the handler stays after the guard, until the process exits
struct sigaction g_previous_int;
struct sigaction g_previous_term;

extern "C" void RecordSignal(int signal) { g_received = signal; }

}  // namespace

InterruptGuard::InterruptGuard(Repeat repeat) {
  g_received = 0;
  struct sigaction action {};
  action.sa_handler = RecordSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = repeat == Repeat::kKill ? SA_RESETHAND : 0;
  g_keep = repeat == Repeat::kRecord;
  sigaction(SIGINT, &action, &g_previous_int);
  sigaction(SIGTERM, &action, &g_previous_term);
}

InterruptGuard::~InterruptGuard() {
  // Under mpirun the job's signals keep coming while a rank exits (mpirun aborts the ranks still
  // running once one has exited non-zero, and a scheduler repeats its SIGTERM): a rank that has
  // written its output must not die of one after main() has returned. The handler only records.
  if (g_keep) return;
  sigaction(SIGINT, &g_previous_int, nullptr);
  sigaction(SIGTERM, &g_previous_term, nullptr);
}

int InterruptGuard::Received() { return static_cast<int>(g_received); }

const char* InterruptGuard::Name(int signal) { return signal == SIGINT ? "SIGINT" : "SIGTERM"; }

}  // namespace hytrack::app
