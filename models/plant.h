#pragma once

#include <memory>
#include <string>

#include "hytrack/models/force.h"

namespace hytrack {

/// The 1-DOF mechanical system (1)–(3) with unit mass and the constraint at x1 = 0:
///   flow  ẋ = (x2, f(t, x) + u + λ),  x ∈ C = [0, ∞) × ℝ,                    (1a), (3a)
///   jump  x⁺ = g(x) = (x1, −ε x2),    x ∈ D = {0} × (−∞, 0),                   (1b), (3b)
/// with the contact force λ of (2) acting only at x = (0, 0).
class Plant {
 public:
  /// @throws std::invalid_argument when `force` is null or ε ∉ (0, 1].
  Plant(std::shared_ptr<const Force> force, double restitution);

  const Force& force() const { return *force_; }
  std::shared_ptr<const Force> force_ptr() const { return force_; }
  /// The restitution coefficient ε ∈ (0, 1] of (1b).
  double restitution() const { return restitution_; }

  /// The jump map g of (1b)/(3b).
  State Jump(const State& x) const { return State(x(0), -restitution_ * x(1)); }

 private:
  std::shared_ptr<const Force> force_;
  double restitution_;
};

}  // namespace hytrack
