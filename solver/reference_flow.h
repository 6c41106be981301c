#pragma once

/// @file
/// The reference copy's exact flow over one segment, for the sliding segments that method affine
/// leaves to CVODE.
///
/// Method affine carries a sliding segment by the sliding field's series when F± are affine and
/// the surface quadratic (affine_sliding_flow.cc); any other sliding segment goes to CVODE Adams
/// (HybridRun's CVODE fallback), the reference copy r of (6) included. Its error there, ~rtol,
/// would stay in r: the integrated reference's impact times are unstable under (14)'s
/// time-based pieces (an impact δ early returns ~3.5 δ early one period later), so 1e-12 after
/// one sliding motion grows to 1e-7 s by t = 27. But the reference's field does not depend on
/// the plant, and on a segment (the model's and the feedforward's pieces frozen) it is affine
/// and time-invariant, ṙ = A r + b, like every other segment of the method. Its flow is the same
/// series as AffineFlowIntegrator's, c_0 = r0, c_1 = A r0 + b, c_{k+1} = A c_k / (k + 1), summed
/// over substeps of 1/(2‖A‖∞), exact to rounding. While it is set, the closed loop reads r from
/// it and CVODE's own copy of r is not used. r is the stacked (r_q, r_v) of 2n entries.

#include <functional>
#include <vector>

#include <Eigen/Core>

namespace hytrack {

class ReferenceFlow {
 public:
  /// ṙ as a function of r on the segment (its pieces and time frozen).
  using Field = std::function<Eigen::VectorXd(const Eigen::VectorXd&)>;

  /// Starts the flow at (t0, r0): A and b from `field` at r0 and r0 + s_i e_i (s_i = max(1,
  /// |r0_i|)), checked at a further state. False (and the flow unset) when the field is not
  /// affine there to 1e-9 of its terms, or not finite.
  bool Start(double t0, const Eigen::VectorXd& r0, const Field& field);
  /// r(t) for t ≥ t0 (and a little before: the series holds on both sides of t0).
  Eigen::VectorXd At(double t) const;

 private:
  // One series step of length tau from z.
  Eigen::VectorXd Advance(const Eigen::VectorXd& z, double tau) const;

  double t0_ = 0.0;
  double h_max_ = 0.0;  // 1/(2‖A‖∞): the terms fall at least like 2^-k/k!
  // A² = 0 (free flight: r̈ constant on the segment): the series ends, r = r0 + c_1 τ + c_2 τ².
  bool polynomial_ = false;
  Eigen::VectorXd c1_, c2_;
  Eigen::MatrixXd a_;
  Eigen::VectorXd b_;
  // r at t0 + k·h_max_, k = 0, 1, …, extended as later times are asked for.
  mutable std::vector<Eigen::VectorXd> knots_;
};

}  // namespace hytrack
