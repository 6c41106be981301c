#pragma once

#include <string>

#include "hytrack/models/force.h"

namespace hytrack {

/// A reference trajectory r of (3) given in closed form together with its impact times, so that
/// the simulator can integrate the plant alone and still count the reference's jumps in j_r.
///
/// Flow interval j is [ImpactTime(j−1), ImpactTime(j)] with ImpactTime(−1) = start of time; the
/// reference jumps (1b) at the end of each interval.
class ReferenceTrajectory {
 public:
  virtual ~ReferenceTrajectory() = default;

  /// r(t, j): the state on flow interval j, extended smoothly a little past its end points.
  virtual State Evaluate(double t, int j) const = 0;

  /// The time of the (j+1)-th impact, i.e. the end of flow interval j (+infinity if none).
  virtual double ImpactTime(int j) const = 0;

  /// The flow-interval index j that contains t (right-continuous: an impact at t belongs to the
  /// interval that starts at t).
  virtual int IntervalAt(double t) const = 0;

  /// One line for reports.
  virtual std::string Describe() const = 0;
};

}  // namespace hytrack
