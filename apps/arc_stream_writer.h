#pragma once

#include <cstdio>
#include <filesystem>
#include <string>

#include "comparison_report.h"
#include "hytrack/controllers/tracking_evaluator.h"
#include "hytrack/solver/arc_observer.h"
#include "progress_meter.h"

namespace hytrack::app {

/// Where a run stands within a comparison, for the progress line.
struct RunProgress {
  ProgressMeter* meter = nullptr;  ///< null: no progress
  int index = 0;                   ///< this run's place (0-based) …
  int count = 1;                   ///< … among the comparison's runs
  std::string law;
  double t0 = 0.0;
  double t_end = 0.0;
  double done_before = 0.0;  ///< simulated seconds of the runs before this one
  double total = 0.0;        ///< simulated seconds of all runs
};

/// Streams one run as it goes (an ArcObserver for Simulator::Simulate()): every row to
/// <dir>/<name>.csv and every event to <dir>/<name>.events.csv, each row evaluated on the way
/// by a TrackingEvaluator, so that memory does not grow with the horizon. `dir` is a staging
/// directory (StagedDirectory): files there replace the old output only as a whole, at commit.
/// Stops the run (SimulationStatus::kInterrupted) when InterruptGuard received a signal or a
/// write failed; Close() then says which.
class ArcStreamWriter : public ArcObserver {
 public:
  /// @throws std::runtime_error when a file cannot be created.
  ArcStreamWriter(const std::filesystem::path& dir, const std::string& name, const ArcLayout& layout,
                  TrackingEvaluator* evaluator, RunProgress progress = {});
  ~ArcStreamWriter() override;
  ArcStreamWriter(const ArcStreamWriter&) = delete;
  ArcStreamWriter& operator=(const ArcStreamWriter&) = delete;

  void OnSample(const ArcSample& sample) override;
  void OnEvent(const HybridEvent& event) override;
  bool KeepGoing(double t) override;

  /// Flushes and closes both files.
  /// @throws std::runtime_error naming the file when a write failed (e.g. the disk is full).
  void Close();

 private:
  void Write(std::FILE* file, const std::string& text, const std::filesystem::path& path);
  void Report(double t);

  std::filesystem::path csv_path_;
  std::filesystem::path events_path_;
  std::FILE* csv_ = nullptr;
  std::FILE* events_ = nullptr;
  ArcLayout layout_;
  TrackingEvaluator* evaluator_;
  RunProgress progress_;
  std::string failure_;  // the first write failure
  long steps_ = 0;
};

}  // namespace hytrack::app
