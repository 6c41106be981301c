#pragma once

// What the n-DOF simulator's tests share: tight solver options, a reference that open-loop
// tests need only because a problem has one, and open-loop inputs as a law.

#include <functional>
#include <memory>
#include <string>
#include <utility>

#include <Eigen/Core>

#include "hytrack/controllers/mechanical_tracking_law.h"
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

// u(t) given as a function of t and the plant only: open-loop inputs and joint-space PDs.
class PlantLaw final : public MechanicalTrackingLaw {
 public:
  using Function =
      std::function<Eigen::VectorXd(const MechanicalModel&, double, const Eigen::VectorXd&, const Eigen::VectorXd&)>;
  explicit PlantLaw(Function f) : f_(std::move(f)) {}
  std::string Name() const override { return "plant-law"; }
  Eigen::VectorXd Control(const MechanicalModel& m, double t, const Eigen::VectorXd&, const Eigen::VectorXd&,
                          const Eigen::VectorXd&, const PlantTerms& x) const override {
    return f_(m, t, x.q, x.v);
  }

 private:
  Function f_;
};

}  // namespace hytrack::testing
