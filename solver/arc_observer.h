#pragma once

/// @file
/// Receiving the hybrid arc while a run goes, instead of (or besides) from SimulationResult at
/// its end: for streamed output, bounded memory on long horizons, progress and interruption.

#include "hytrack/solver/hybrid_arc.h"

namespace hytrack {

/// Called by Simulator::Simulate() from the thread that runs it, in hybrid-time order:
/// every row of the arc (OnSample) and every entry of the event log (OnEvent), exactly the rows
/// and events SimulationResult::arc would hold, and KeepGoing() after every integrator step.
/// When a run is given an observer, SimulationResult::arc stays empty: the observer is the
/// only consumer, so memory does not grow with the horizon unless the observer keeps rows.
class ArcObserver {
 public:
  virtual ~ArcObserver() = default;

  /// A row of the arc, in the order SimulationResult::arc::samples would hold it.
  virtual void OnSample(const ArcSample& sample) = 0;
  /// An entry of the event log, in the order SimulationResult::arc::events would hold it.
  virtual void OnEvent(const HybridEvent& event) = 0;
  /// After each integrator step (and the event it ended at, if any), with the time reached [s];
  /// returning false ends the run there with SimulationStatus::kInterrupted (the arc up to `t`
  /// is kept, its last row at `t`). Must be cheap: it is called once per step.
  virtual bool KeepGoing(double /*t*/) { return true; }
};

}  // namespace hytrack
