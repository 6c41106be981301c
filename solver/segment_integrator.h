#pragma once

/// @file
/// The continuous part of a hybrid run: integrates the flow of (6a) in the segment's frozen mode
/// from one restart to the next root or stop time. The simulator's hybrid loop (HybridRun) owns
/// the hybrid logic and its integrators; CvodeIntegrator (Adams, BDF) and AffineFlowIntegrator
/// (the exact flow of an affine right-hand side) implement this interface.

#include <string>
#include <vector>

#include "hytrack/solver/simulation_result.h"

namespace hytrack {

/// The continuous system seen by an integrator: ẏ = F(t, y) and root functions g(t, y), both on
/// raw arrays. A callback returns 0 on success and a negative value on failure.
struct SegmentSystem {
  using RightHandSide = int (*)(double t, const double* y, double* ydot, void* data);
  using RootFunctions = int (*)(double t, const double* y, double* g, void* data);

  int size = 0;                  ///< number of states, > 0
  RightHandSide rhs = nullptr;   ///< F
  RootFunctions roots = nullptr; ///< g
  void* data = nullptr;          ///< passed to both callbacks
  /// One entry per root function: −1 reports only decreasing crossings, +1 only increasing
  /// ones, 0 both (CVodeSetRootDirection).
  std::vector<int> root_directions;
  /// Per root function: the index of the function whose rate it is (a companion that reveals
  /// that function's extrema, RootLayout), or −1. Empty: none. An integrator that decides a
  /// function's sign rigorously (AffineFlowIntegrator) may ignore its companion.
  std::vector<int> companion_of;

  /// Filippov sliding on a surface s = 0 (optional: the hybrid loop sets them for the sliding
  /// segments of method affine). side_rhs gives F₊ (side +1) or F₋ (side −1), the fields of the
  /// modes on the two sides, and surface gives s, so that an integrator can carry the sliding
  /// field F = F₋ + α (F₊ − F₋), α = (−k s − ṡ₋)/(ṡ₊ − ṡ₋) (SlidingWeight, k the
  /// stabilization), as a series (AffineFlowIntegrator) instead of sampling rhs.
  using SideRightHandSide = int (*)(double t, const double* y, int side, double* ydot, void* data);
  using SurfaceFunction = int (*)(double t, const double* y, double* s, void* data);
  SideRightHandSide side_rhs = nullptr;
  SurfaceFunction surface = nullptr;
  double sliding_stabilization = 0.0;
};

/// Return flags of SegmentIntegrator::Step, the same values as CVODE's.
enum StepFlag : int {
  kStepTaken = 0,   ///< CV_SUCCESS
  kStepStop = 1,    ///< CV_TSTOP_RETURN: reached the stop time
  kStepRoot = 2,    ///< CV_ROOT_RETURN: a root function crossed zero
};

class SegmentIntegrator {
 public:
  virtual ~SegmentIntegrator() = default;

  /// Starts a segment at (t, y) that must end at `stop_time` at the latest: the state may have
  /// jumped and the right-hand side may have changed since the last step.
  virtual void Restart(double t, const double* y, double stop_time) = 0;

  /// Takes one step towards the stop time. On success returns a StepFlag and writes the time
  /// and state reached; on failure returns a negative CVODE flag (e.g. CV_RHSFUNC_FAIL) and
  /// leaves *t and y unspecified.
  virtual int Step(double* t, double* y) = 0;

  /// After kStepRoot: per root function, +1 or −1 for a crossing in that direction, else 0.
  virtual void RootsFound(int* found) const = 0;

  /// The state at time t inside the last step (dense output); false when t is outside it.
  virtual bool Dense(double t, double* y) const = 0;

  /// Roots up to `window` after the stop time of the current segment are the stop's event time:
  /// an integrator that can see them from its last step (AffineFlowIntegrator) reports such a
  /// root, at its own time past the stop, instead of the stop, and the caller takes the stop with
  /// it. Reset to 0 by every Restart; an integrator that cannot look past its stop ignores it.
  virtual void SetStopWindow(double /*window*/) {}

  /// Declares that the next segment's right-hand side and root functions are the same functions
  /// as those of every segment restarted with an equal `key` (the discrete phase that selects
  /// them), so that the integrator may use again what it derived from them at an earlier
  /// restart. An empty key promises nothing. Applies to the next Restart only.
  virtual void SetSegmentKey(const std::vector<double>& /*key*/) {}

  /// True when the integrator does not use root function `i` in the current segment (a
  /// companion whose function it decides rigorously); the system may then skip computing it.
  virtual bool Ignores(int /*i*/) const { return false; }

  /// Whether the last Restart prepared the segment; false: the next Step fails with LastError()
  /// (a caller with another integrator for the segment may use that instead). True by default.
  virtual bool Ready() const { return true; }

  /// The integrator's own message for its last failure, or "".
  virtual std::string LastError() const = 0;

  /// Adds the counters since construction to `stats` (restarts are counted by the caller).
  virtual void AddStatistics(SimulationStatistics* stats) const = 0;
};

}  // namespace hytrack
