#pragma once

/// @file
/// The reference r of a tracking run: an impacting trajectory of the model with its impact
/// times and its feedforward u_ff, the solution of (3) under u_ff that the extended system (6)
/// tracks. The simulator evaluates its closed form (ReferenceSource::kClosedForm) or integrates
/// the reference copy from its start under u_ff (kIntegrated) and counts its jumps in j_r.

#include <limits>
#include <string>

#include <Eigen/Core>

namespace hytrack {

/// Flight k runs from ImpactTime(k − 1) to ImpactTime(k); the reference jumps at the end of
/// each. Within a flight q̈ and u_ff may jump at breakpoints (NextBreakpoint); a `piece` (as
/// Force::Piece) names the part between two of them, so that the value at a breakpoint itself
/// is never ambiguous: the simulator fixes the piece for each segment it integrates.
/// Implementations are stateless and thread-safe (const).
class Reference {
 public:
  virtual ~Reference() = default;

  /// n, the size of q and v.
  virtual int num_dofs() const = 0;
  /// False for a reference given only by its feedforward (its start is the problem's): then
  /// only ReferenceSource::kIntegrated applies, and ImpactTime, FlightAt, Evaluate and
  /// EvaluateOnFlight are not called.
  virtual bool HasClosedForm() const { return true; }
  /// The end of flight k, the time of the reference's impact after it; increasing in k,
  /// +infinity when the flight never ends.
  virtual double ImpactTime(long k) const = 0;
  /// The flight that contains t (right-continuous: at an impact time the flight that starts
  /// there). The flights a run meets are FlightAt(t0), FlightAt(t0) + 1, … .
  virtual long FlightAt(double /*t*/) const { return 0; }
  /// (q, v) at time t on the flight that contains t.
  virtual void Evaluate(double t, Eigen::VectorXd* q, Eigen::VectorXd* v) const = 0;
  /// (q, v, q̈) on flight k, piece `piece`, at time t, extended smoothly past the flight's ends
  /// (what an integrator needs near an impact). `a` may be null: (q, v) only.
  virtual void EvaluateOnFlight(double t, long k, int piece, Eigen::VectorXd* q, Eigen::VectorXd* v,
                                Eigen::VectorXd* a) const = 0;
  /// u_ff at time t on piece `piece`, into *u (n): the generalised force (B = I) under which
  /// the model follows the reference, M(q) q̈ + h(t, q, v).
  virtual void CalcFeedforward(double t, int piece, Eigen::VectorXd* u) const = 0;
  /// True when q̈ is defined by the model's dynamics under u_ff, M(q)⁻¹(u_ff − h(t, q, v)), as
  /// for a 1-DOF closed form r̈ = f(t, r) + u_ff: the simulator then computes q̈ from the model
  /// on the segment's piece (a force with breakpoints), not from EvaluateOnFlight. False by
  /// default (q̈ is the reference's own, as a generated flight's).
  virtual bool AccelerationFromTheModel() const { return false; }
  /// True when u_ff is constant on each piece (a function of t that changes only at
  /// breakpoints): then the integrated reference copy needs no time basis under method affine.
  virtual bool FeedforwardConstantOnPieces() const { return false; }
  /// The piece of [t_begin, t_end], an interval no breakpoint splits; 0 without breakpoints.
  virtual int Piece(double /*t_begin*/, double /*t_end*/) const { return 0; }
  /// The first breakpoint after t; +infinity when there is none.
  virtual double NextBreakpoint(double /*t*/) const { return std::numeric_limits<double>::infinity(); }
  /// One line for reports.
  virtual std::string Describe() const = 0;
};

}  // namespace hytrack
