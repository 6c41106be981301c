#pragma once

#include <functional>
#include <string>

#include "hytrack/models/force.h"

namespace hytrack {

/// Any C++ callable f(t, x1, x2) as a smooth force (no breakpoints).
class CallableForce final : public Force {
 public:
  /// f(t [s], x1 [m], x2 [m/s]) → [m/s^2].
  using Function = std::function<double(double t, double x1, double x2)>;

  /// @throws std::invalid_argument when `function` is empty.
  explicit CallableForce(Function function, std::string description = "user callable");

  double Value(double t, double x1, double x2, int piece) const override;
  std::string Describe() const override { return description_; }

 private:
  Function function_;
  std::string description_;
};

}  // namespace hytrack
