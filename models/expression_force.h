#pragma once

/// @file
/// A force f(t, x1, x2) — or a feedforward u_ff(t) — written as a muparser expression, with
/// optional time breakpoints at which it may be discontinuous.

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "hytrack/models/force.h"

namespace mu {
class Parser;
}

namespace hytrack {

/// Where a discontinuous expression may jump: the times `times` (strictly increasing, ≥ 0) and,
/// when `period` > 0, the same times shifted by every k·period, k = 1, 2, … (then every time must
/// lie in [0, period)).
struct BreakpointSchedule {
  std::vector<double> times;
  double period = 0.0;  ///< [s], 0 means not periodic

  /// Finite, strictly increasing, ≥ 0, and inside [0, period) when periodic.
  bool IsValid(std::string* error) const;
  /// The smallest breakpoint strictly greater than t, or +infinity.
  double Next(double t) const;
  /// The number of breakpoints ≤ t (the index of the smooth piece holding just after t).
  int CountUpTo(double t) const;
  /// Where piece `piece` starts: its opening breakpoint, or 0 for piece 0.
  double PieceStart(int piece) const;
};

/// f(t, x1, x2) given as text, evaluated with muparser.
///
/// Variables: `t` [s], `x1` [m], `x2` [m/s], `piece` (the index of the smooth piece between
/// breakpoints, 0 before the first) and `tau` (time since the piece's starting breakpoint, or t on
/// piece 0). The simulator freezes `piece` on each segment, so an expression that branches on
/// `piece` or `tau` (not on t) extends each piece smoothly past its breakpoints, as Force requires.
/// Functions: muparser's built-ins (sin, cos, exp, sqrt, abs, sign, min, max, `?:`, …) plus
/// floor(a), ceil(a) and mod(a, b) = a − b·floor(a/b). Named constants (e.g. G) may be supplied.
///
/// Not thread-safe: muparser evaluates through mutable state, so one ExpressionForce must not be
/// evaluated from two threads at once. Build one per concurrent run (sweeps do).
class ExpressionForce final : public Force {
 public:
  /// @param expression  the text, e.g. "-G - k*x1 - c*x2 + A*cos(w*t)".
  /// @param constants   names and values usable in `expression`.
  /// @param breakpoints where the expression may jump (BreakpointSchedule).
  /// @throws std::invalid_argument when the expression does not parse (with muparser's message
  ///         and the position), uses an unknown name, or the schedule or a constant is invalid.
  ExpressionForce(std::string expression, std::map<std::string, double> constants = {},
                  BreakpointSchedule breakpoints = {});
  ~ExpressionForce() override;
  ExpressionForce(const ExpressionForce&) = delete;
  ExpressionForce& operator=(const ExpressionForce&) = delete;

  /// The expression's value; a NaN or infinite value is returned as is (the simulator reports it
  /// as a model failure with time and state). @throws std::runtime_error on an evaluation error.
  double Value(double t, double x1, double x2, int piece) const override;
  int Piece(double t_begin, double t_end) const override;
  double NextBreakpoint(double t) const override;
  std::string Describe() const override;

  /// True when the expression reads x1 or x2 (a feedforward u_ff(t) must not).
  bool DependsOnState() const { return depends_on_state_; }
  /// True when the expression reads none of t, tau, x1, x2: a constant on each piece, such as
  /// "-G" or (14) written with `piece`. Affinity in x1, x2 is not decided from the text, so a
  /// spring written as an expression is not recognised (the standard force is).
  bool IsAffine() const override { return constant_on_pieces_; }
  const std::string& expression() const { return expression_; }

 private:
  std::string expression_;
  std::map<std::string, double> constants_;
  BreakpointSchedule breakpoints_;
  std::unique_ptr<mu::Parser> parser_;
  bool depends_on_state_ = false;
  bool constant_on_pieces_ = false;
  // Bound to the parser's variables; written by Value().
  mutable double t_ = 0.0, x1_ = 0.0, x2_ = 0.0, piece_ = 0.0, tau_ = 0.0;
};

}  // namespace hytrack
