#pragma once

/// @file
/// The time basis that keeps the generated reference's quintic flights inside an affine,
/// time-invariant closed loop (MechanicalSimulator under method affine).

#include <Eigen/Core>

#include "hytrack/models/periodic_impacting_reference.h"

namespace hytrack {

/// z = (1, s, s², …, s⁵) with s = τ/T, τ the time since the current flight began and T the
/// period: ż_0 = 0, ż_k = (k/T) z_{k−1}. A flight's (q, v, q̈) are linear in z, so a closed loop
/// that is affine in the state with them stays affine and time-invariant when z is appended to
/// the state. Normalising by T keeps ‖A‖, and with it the number of exact steps, small.
class ReferenceTimeBasis {
 public:
  static constexpr int kSize = 6;

  /// The matrices of (q, v, q̈) = (Q, V, A) z, built once per run from the flights'
  /// polynomial coefficients.
  explicit ReferenceTimeBasis(const PeriodicImpactingReference& reference);

  /// (q, v, q̈) of the flight at the basis `z` (kSize values).
  void Evaluate(const double* z, Eigen::VectorXd* q, Eigen::VectorXd* v, Eigen::VectorXd* a) const;
  /// z at time t on flight `flight` (from t0 + flight·T), exact powers of τ/T: set at every
  /// restart, so the basis never drifts.
  void Set(double t, long flight, double* z) const;
  /// ż at z.
  void Derivative(const double* z, double* dz) const;

 private:
  double t0_ = 0.0;
  double period_ = 1.0;
  Eigen::MatrixXd q_, v_, a_;
};

}  // namespace hytrack
