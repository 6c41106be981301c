#pragma once

#include <chrono>
#include <string>

namespace hytrack::app {

/// Progress on stderr for long work (sweeps, long single runs): a bar redrawn in place when
/// stderr is a terminal, otherwise one line per `interval` seconds; rate and ETA from the work
/// done since the meter was made. Silent for the first `quiet_for` seconds, so that short runs
/// print nothing.
class ProgressMeter {
 public:
  /// `label`: the line's prefix ("sweep", "compare"); `unit`: what `done` counts, per second
  /// in the rate ("points", "simulated s"); `rate_factor` scales the rate (MPI ranks).
  ProgressMeter(std::string label, std::string unit, double interval, double quiet_for = 0.0,
                double rate_factor = 1.0);
  ~ProgressMeter();
  ProgressMeter(const ProgressMeter&) = delete;
  ProgressMeter& operator=(const ProgressMeter&) = delete;

  /// `detail` says where the work is ("12/100 points", "law 2/3 'ideal': t = 1200/10000 s").
  /// Cheap when nothing is due: a clock read.
  void Update(double done, double total, const std::string& detail);
  /// Whether Update() would print now (lets the caller skip formatting `detail`).
  bool Due() const;
  /// Ends a bar on a terminal with a newline (also done by the destructor).
  void Finish();

 private:
  using Clock = std::chrono::steady_clock;
  double Elapsed() const;

  std::string label_;
  std::string unit_;
  double interval_;
  double quiet_for_;
  double rate_factor_;
  bool tty_;
  bool open_bar_ = false;
  Clock::time_point start_ = Clock::now();
  double last_print_ = -1e300;
};

}  // namespace hytrack::app
