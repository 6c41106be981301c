#include "hytrack/controllers/one_dof_tracking_law.h"

#include <stdexcept>

namespace hytrack {
namespace {

State Of(const Eigen::VectorXd& q, const Eigen::VectorXd& v) { return State(q(0), v(0)); }

}  // namespace

OneDofTrackingLaw::OneDofTrackingLaw(std::shared_ptr<const TrackingController> law) : law_(std::move(law)) {
  if (!law_) throw std::invalid_argument("OneDofTrackingLaw: law = null. Violated constraint: a law.");
  if (law_->UsesImpactHistory()) {
    throw std::invalid_argument("OneDofTrackingLaw: law = " + law_->Name() +
                                ". Violated constraint: a law that does not read the impact history (the n-DOF "
                                "reference-spreading laws are MechanicalReferenceSpreadingLaw).");
  }
}

Eigen::VectorXd OneDofTrackingLaw::Control(const MechanicalModel& model, double t, const Eigen::VectorXd& r_q,
                                           const Eigen::VectorXd& r_v, const Eigen::VectorXd& r_a,
                                           const PlantTerms& x) const {
  return ControlInMode(model, t, r_q, r_v, r_a, x, law_->ModeFromSigns(nullptr));
}

Eigen::VectorXd OneDofTrackingLaw::ControlInMode(const MechanicalModel& model, double t, const Eigen::VectorXd& r_q,
                                                 const Eigen::VectorXd& r_v, const Eigen::VectorXd& r_a,
                                                 const PlantTerms& x, int mode) const {
  if (model.num_dofs() != 1 || x.M.size() != 1 || x.M(0, 0) != 1.0) {
    throw std::invalid_argument("OneDofTrackingLaw: model = " + model.Describe() +
                                ". Violated constraint: n = 1 and M = 1 (the plant (1)) for the 1-DOF law " + law_->Name() + ".");
  }
  Eigen::VectorXd h_r;
  model.CalcBiasTerm(t, r_q, r_v, &h_r);
  ModelTerms terms;
  terms.f_x = -x.h(0);
  terms.f_r = -h_r(0);
  terms.u_ff = r_a(0) - terms.f_r;  // (1a) for the reference: r̈ = f(t, r) + u_ff
  return Eigen::VectorXd::Constant(1, law_->Control(t, Of(r_q, r_v), Of(x.q, x.v), terms, mode));
}

void OneDofTrackingLaw::SwitchingFunctions(const MechanicalModel& /*model*/, double t, const Eigen::VectorXd& r_q,
                                           const Eigen::VectorXd& r_v, const Eigen::VectorXd& x_q,
                                           const Eigen::VectorXd& x_v, double* s) const {
  law_->SwitchingFunctions(t, Of(r_q, r_v), Of(x_q, x_v), s);
}

bool OneDofTrackingLaw::SwitchingRates(const MechanicalModel& /*model*/, double t, const Eigen::VectorXd& r_q,
                                       const Eigen::VectorXd& r_v, const Eigen::VectorXd& r_a,
                                       const Eigen::VectorXd& x_q, const Eigen::VectorXd& x_v,
                                       const Eigen::VectorXd& x_a, double* s_dot) const {
  return law_->SwitchingRates(t, Of(r_q, r_v), Of(x_q, x_v), Of(r_v, r_a), Of(x_v, x_a), s_dot);
}

}  // namespace hytrack
