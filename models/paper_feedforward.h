#pragma once

#include <string>

#include "hytrack/models/force.h"

namespace hytrack {

/// Parameters of the bouncing-ball example of Section V: gravity f = −G, restitution ε and the
/// launch speed v of the periodic reference (15).
struct BouncingBallParameters {
  double gravity = 10.0;     ///< G > 0 [m/s^2]
  double restitution = 0.5;  ///< ε ∈ (0, 1]
  double launch_speed = 5.0; ///< v > 0 [m/s], the reference's post-impact speed

  /// G, v > 0 and ε ∈ (0, 1], all finite; the message names the field, its value and the rule.
  bool IsValid(std::string* error) const;

  /// v/(Gε²): time from an impact to the apex, where (14) switches off [s].
  double ApexTime() const;
  /// (v/(εG))(1 + 1/ε): the period of τ(t) in (14) and of the reference (15) [s].
  double Period() const;
};

/// The periodic feedforward (14):
///   u_ff(t) = (1 − ε²)G  if τ(t) < v/(Gε²),   0 otherwise,   τ(t) = t mod Period().
/// It is discontinuous at t = kT and t = kT + v/(Gε²); both are declared as breakpoints.
class PaperFeedforward final : public Force {
 public:
  /// @throws std::invalid_argument when `parameters` is not valid.
  explicit PaperFeedforward(const BouncingBallParameters& parameters);

  double Value(double t, double x1, double x2, int piece) const override;
  int Piece(double t_begin, double t_end) const override;
  double NextBreakpoint(double t) const override;
  bool IsAffine() const override { return true; }  // constant on each piece
  std::string Describe() const override;

 private:
  BouncingBallParameters parameters_;
  double period_;
  double apex_time_;
};

}  // namespace hytrack
