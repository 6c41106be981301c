#pragma once

// What the n-DOF simulator's tests share: tight solver options and a reference that open-loop
// tests need only because a problem has one.

#include <memory>
#include <utility>

#include <Eigen/Core>

#include "hytrack/models/periodic_impacting_reference.h"
#include "hytrack/solver/simulator_options.h"

namespace hytrack::testing {

inline SimulatorOptions Tight(IntegrationMethod method = IntegrationMethod::kAdams) {
  SimulatorOptions o;
  o.method = method;
  o.rtol = 1e-11;
  o.atol = 1e-11;
  o.output_dt = 0.01;
  return o;
}

// A reference the open-loop tests do not use but the problem needs: impacts of q1 at 0.
inline std::shared_ptr<const PeriodicImpactingReference> AnyReference(std::shared_ptr<const MechanicalModel> model,
                                                                     Eigen::VectorXd q_impact, Eigen::VectorXd v_pre,
                                                                     double period) {
  PeriodicReferenceOptions o;
  o.q_impact = std::move(q_impact);
  o.v_pre = std::move(v_pre);
  o.period = period;
  return std::make_shared<PeriodicImpactingReference>(model, o);
}

}  // namespace hytrack::testing
