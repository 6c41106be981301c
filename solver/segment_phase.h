#pragma once

/// @file
/// (internal) What the hybrid loop freezes on each segment.

#include <limits>
#include <vector>

#include <Eigen/Core>

#include "hytrack/controllers/impact_history.h"
#include "hytrack/solver/sliding_motion.h"

namespace hytrack {

/// What is frozen on a segment. HybridRun sets it between segments; the model reads it.
template <int N>
struct SegmentPhase {
  using Input = Eigen::Matrix<double, N, 1>;
  int mode = 0;              ///< the law's mode (while sliding: the mode on the side s > 0)
  bool contact = false;      ///< persistent contact: λ holds the plant on the constraint
  SlidingSurface sliding;    ///< the sliding motion the segment follows, if any
  int model_piece = 0;       ///< MechanicalModel::Piece (a 1-DOF force's)
  int reference_piece = 0;   ///< Reference::Piece (the feedforward's)
  long flight = 0;           ///< closed-form reference: the flight it is evaluated on
  std::vector<int> signs;    ///< the switching functions' signs (±1)
  std::vector<char> watched; ///< which of them can end the mode (TrackingLaw::Watches)
  /// Sampled-data implementation: u is the held input, the mode changes only at updates, and no
  /// switching function is watched.
  bool sampled = false;
  Input held_input;          ///< the zero-order hold's u (0 before the first update)
  /// The segment's integrator is the exact flow: no constraint stabilisation in contact.
  bool exact = false;
  /// The open time interval the law is evaluated in on this segment (a law with breakpoints).
  double law_from = -std::numeric_limits<double>::infinity();
  double law_to = std::numeric_limits<double>::infinity();
  /// The impacts so far, for laws whose mode follows them.
  ImpactHistory history;
};

}  // namespace hytrack
