#pragma once

#include <string>

#include "hytrack/models/paper_feedforward.h"
#include "hytrack/models/reference_trajectory.h"

namespace hytrack {

/// The analytic reference (15) of Section V: launched at (0, v) at t = 0, decelerated by
/// G − u_ff = Gε² up to its apex at τ = v/(Gε²), then in free fall under G until it hits the
/// constraint at τ = T with velocity −v/ε, which (1b) maps back to v.
class PaperReference final : public ReferenceTrajectory {
 public:
  /// @throws std::invalid_argument when `parameters` is not valid.
  explicit PaperReference(const BouncingBallParameters& parameters);

  State Evaluate(double t, int j) const override;
  double ImpactTime(int j) const override { return (j + 1) * period_; }
  int IntervalAt(double t) const override;
  std::string Describe() const override;

 private:
  BouncingBallParameters parameters_;
  double period_;
  double apex_time_;
};

}  // namespace hytrack
