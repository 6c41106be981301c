#pragma once

/// @file
/// The force interface f(t, x) of the 1-DOF system (1)/(3), also used for the feedforward
/// u_ff(t), which is a force that ignores the state.

#include <limits>
#include <string>

#include <Eigen/Core>

namespace hytrack {

/// A 1-DOF state col(position, velocity), position measured from the constraint x1 = 0.
using State = Eigen::Vector2d;

/// A force f(t, x1, x2) per unit mass [m/s^2] that may be discontinuous at isolated times.
///
/// A discontinuous force is smooth on each *piece* between consecutive time breakpoints. The
/// simulator asks for the piece active on a segment once, freezes it, and evaluates Value() with
/// that piece for every time in the segment, including the segment's end point and slightly
/// beyond it. Value() must therefore extend each piece smoothly past its breakpoints: CVODE never
/// sees a discontinuity inside a segment (CVODE guide, "rootfinding").
class Force {
 public:
  virtual ~Force() = default;

  /// f(t, x1, x2) on piece `piece` (see Piece()).
  virtual double Value(double t, double x1, double x2, int piece) const = 0;

  /// The piece that holds on the open interval (t_begin, t_end) between two consecutive
  /// breakpoints. The default is a force without breakpoints: piece 0.
  virtual int Piece(double t_begin, double t_end) const;

  /// The smallest breakpoint strictly greater than t, or +infinity.
  virtual double NextBreakpoint(double t) const;

  /// True when, on every piece, Value() is an affine function of (x1, x2) that does not depend
  /// on t (constant, spring, damper; a piecewise-constant feedforward). Such models can run with
  /// IntegrationMethod::kAffine. The default is false.
  virtual bool IsAffine() const { return false; }

  /// One line for reports, e.g. "constant -10".
  virtual std::string Describe() const = 0;
};

}  // namespace hytrack
