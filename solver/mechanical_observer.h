#pragma once

/// @file
/// Receiving an n-DOF run's rows while it goes (the n-DOF ArcObserver): streamed output, bounded
/// memory on long horizons, progress and interruption.

#include "hytrack/solver/mechanical_problem.h"

namespace hytrack {

/// Called by MechanicalSimulator::Simulate() from the thread that runs it, in time order. With
/// an observer, MechanicalResult::samples stays empty (the observer is the only consumer of the
/// rows); the events are given to OnEvent and kept in MechanicalResult::events as well (the
/// summary needs them, and SimulatorOptions::max_events bounds them).
class MechanicalObserver {
 public:
  virtual ~MechanicalObserver() = default;
  /// A row, in the order MechanicalResult::samples would hold it.
  virtual void OnSample(const MechanicalSample& sample) = 0;
  /// An event, when it happens.
  virtual void OnEvent(const MechanicalEvent& /*event*/) {}
  /// After each integrator step, with the time reached [s]; false ends the run there with
  /// SimulationStatus::kInterrupted (its last row at t). Must be cheap.
  virtual bool KeepGoing(double /*t*/) { return true; }
};

}  // namespace hytrack
