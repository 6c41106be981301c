#pragma once

/// @file
/// The recorded hybrid arc of the extended system (6): samples on the hybrid time domain and the
/// event log.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "hytrack/models/force.h"

namespace hytrack {

/// Why a row of the arc was recorded.
enum class SampleKind {
  kGrid,      ///< on the user's uniform grid, from CVODE's dense output
  kPreJump,   ///< (t, j) just before a jump
  kPostJump,  ///< (t, j + 1) just after it
  kEnd,       ///< the last point reached
  kStart,     ///< the initial point, recorded as such when there is no output grid
};

/// One row of the hybrid arc at hybrid time (t, j_r, j_x).
struct ArcSample {
  double t = 0.0;
  int j_r = 0;  ///< reference jumps so far
  int j_x = 0;  ///< plant jumps so far
  State r = State::Zero();  ///< reference (r1 [m], r2 [m/s])
  State x = State::Zero();  ///< plant (x1 [m], x2 [m/s])
  double u = 0.0;       ///< control input [m/s^2]
  double lambda = 0.0;  ///< contact force (2) on the plant [m/s^2], nonzero only while stuck
  int mode = 0;         ///< the controller's mode (while sliding: the mode on the side s_i > 0)
  /// While sliding on a switching surface s_i = 0: the mode on the side s_i < 0 (the row's u is
  /// then Filippov's equivalent control between `mode` and this mode); −1 otherwise.
  int sliding_mode = -1;
  SampleKind kind = SampleKind::kGrid;

  bool sliding() const { return sliding_mode >= 0; }
};

/// What happened at a HybridEvent.
enum class EventKind {
  kImpact,      ///< jump (1b) of one or both copies
  kModeSwitch,  ///< the controller's mode changed at a switching root
  kBreakpoint,  ///< a time breakpoint of the force or feedforward
  kZeno,        ///< impacts of the plant accumulate (value: accumulation time t∞)
  kStick,       ///< the plant enters the constrained phase x = (0, 0) (value: start time)
  kLiftOff,     ///< f + u turned positive: the plant leaves the constraint
  kSlidingStart,  ///< a sliding motion on a switching surface begins (see HybridEvent::sliding)
  kSlidingEnd,    ///< it ends: a field turned away (α = 0 or 1), an impact, a breakpoint, …
};

/// Which copy of (6) an event concerns (kBoth: simultaneous impacts, (6b) and (6c) together).
enum class EventCopy { kNone, kReference, kPlant, kBoth };

/// Names as in summary.json and the Python event log, e.g. "impact", "plant", "pre_jump".
std::string ToString(EventKind kind);
std::string ToString(EventCopy copy);
std::string ToString(SampleKind kind);

/// A sliding motion's surface and Filippov's quantities at a kSlidingStart or kSlidingEnd event.
struct SlidingInfo {
  int function = -1;       ///< index i of the switching function s_i whose surface it is
  int mode_positive = 0;   ///< the law's mode on the side s_i > 0
  int mode_negative = 0;   ///< the law's mode on the side s_i < 0
  double rate_positive = 0.0;  ///< ṡ_i along the positive side's field
  double rate_negative = 0.0;  ///< ṡ_i along the negative side's field
  /// Filippov's weight of the positive side's field, α = ṡ₋/(ṡ₋ − ṡ₊) (NaN if ṡ₊ = ṡ₋).
  double alpha = 0.0;
  /// At kSlidingEnd: why it ended ("alpha = 1", "alpha = 0", "impact", "breakpoint",
  /// "partition", "end"); at kSlidingStart: "".
  std::string reason;
};

/// One entry of the event log.
struct HybridEvent {
  double t = 0.0;
  EventKind kind = EventKind::kImpact;
  EventCopy copy = EventCopy::kNone;
  Eigen::Vector4d pre = Eigen::Vector4d::Zero();   ///< (r1, r2, x1, x2) before
  Eigen::Vector4d post = Eigen::Vector4d::Zero();  ///< (r1, r2, x1, x2) after
  int mode_before = 0;
  int mode_after = 0;
  int j_r = 0;  ///< counters after the event
  int j_x = 0;
  double value = 0.0;  ///< kind-specific, see EventKind
  SlidingInfo sliding;  ///< kSlidingStart and kSlidingEnd only
};

/// A time interval on which the plant rested on the constraint; end < 0 when it never lifted off.
struct StickingInterval {
  double start = 0.0;
  double end = -1.0;
  bool open() const { return end < 0.0; }
};

/// A time interval of a sliding motion on the surface s_function = 0 between two modes; end < 0
/// when the run ended sliding.
struct SlidingInterval {
  double start = 0.0;
  double end = -1.0;
  int function = -1;
  int mode_positive = 0;
  int mode_negative = 0;
  SlidingInfo entry;  ///< Filippov's quantities at the start
  SlidingInfo exit;   ///< … and at the end, with its reason (default while open)
  bool open() const { return end < 0.0; }
};

/// The hybrid arc: rows in hybrid-time order (t non-decreasing, j_r and j_x stepping by one at
/// jumps) and the event log.
struct HybridArc {
  std::vector<ArcSample> samples;
  std::vector<HybridEvent> events;

  /// Times of the impacts of the reference (copy = kReference or kBoth).
  std::vector<double> ReferenceImpactTimes() const;
  /// Times of the impacts of the plant.
  std::vector<double> PlantImpactTimes() const;
  /// Sticking intervals from the kStick / kLiftOff events; start is the accumulation time.
  std::vector<StickingInterval> StickingIntervals() const;
  /// Sliding intervals from the kSlidingStart / kSlidingEnd events.
  std::vector<SlidingInterval> SlidingIntervals() const;
  /// Number of events of one kind.
  long Count(EventKind kind) const;
};

}  // namespace hytrack
