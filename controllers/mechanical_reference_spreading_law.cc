#include "hytrack/controllers/mechanical_reference_spreading_law.h"

#include <climits>
#include <stdexcept>
#include <utility>

#include "hytrack/models/validation.h"

namespace hytrack {

MechanicalReferenceSpreadingLaw::MechanicalReferenceSpreadingLaw(
    Eigen::MatrixXd kp, Eigen::MatrixXd kd, std::shared_ptr<const PeriodicImpactingReference> reference,
    const ReferenceSpreadingOptions& options, std::string name)
    : kp_(std::move(kp)), kd_(std::move(kd)), reference_(std::move(reference)), options_(options),
      name_(std::move(name)) {
  if (kp_.rows() != kp_.cols() || kd_.rows() != kd_.cols() || kp_.rows() != kd_.rows() ||
      !kp_.allFinite() || !kd_.allFinite()) {
    throw std::invalid_argument("law '" + name_ + "': K_p and K_d must be finite n x n matrices");
  }
  if (!reference_) throw std::invalid_argument("law '" + name_ + "': no reference");
  ThrowIfInvalid(options_);
  const double period = reference_->options().period;
  window_ = options_.extension.window > 0.0 ? options_.extension.window
                                            : options_.extension.window_fraction * period;
}

SpreadingSchedule MechanicalReferenceSpreadingLaw::Schedule() const {
  const PeriodicImpactingReference* r = reference_.get();
  return SpreadingSchedule{options_, window_, INT_MAX, [r](int k) { return r->ImpactTime(k); }};
}

int MechanicalReferenceSpreadingLaw::HistoryMode(double t, const MechanicalImpactHistory& h) const {
  return Schedule().Mode(t, h.reference_jumps, h.last_plant_impact, h.previous_plant_impact);
}

double MechanicalReferenceSpreadingLaw::NextHistoryTime(double t, const MechanicalImpactHistory& h) const {
  return Schedule().NextTime(t, h.reference_jumps, h.last_plant_impact, h.previous_plant_impact);
}

Eigen::VectorXd MechanicalReferenceSpreadingLaw::Control(const MechanicalModel& model, double t,
                                                         const Eigen::VectorXd& r_q, const Eigen::VectorXd& r_v,
                                                         const Eigen::VectorXd& r_a, const PlantTerms& x) const {
  return ControlInMode(model, t, r_q, r_v, r_a, x, kSpreadNominal);
}

Eigen::VectorXd MechanicalReferenceSpreadingLaw::ControlInMode(const MechanicalModel& /*model*/, double t,
                                                               const Eigen::VectorXd& r_q, const Eigen::VectorXd& r_v,
                                                               const Eigen::VectorXd& r_a, const PlantTerms& x,
                                                               int mode) const {
  Eigen::VectorXd q = r_q, v = r_v, a = r_a;
  const int jumps = x.history != nullptr ? x.history->reference_jumps : 0;
  if ((mode == kSpreadAnte || mode == kSpreadInterimReference) && jumps > 0) {
    reference_->EvaluateOnFlight(t, jumps - 1, &q, &v, &a);  // the flight that ended at t_k, continued
  } else if (mode == kSpreadPost) {
    reference_->EvaluateOnFlight(t, jumps + 1, &q, &v, &a);  // the flight that starts at t_k, run backwards
  }
  Eigen::VectorXd command = a - kp_ * (x.q - q);
  if (mode != kSpreadInterimReference && mode != kSpreadInterimPlant) command -= kd_ * (x.v - v);
  return x.M * command + x.h;
}

}  // namespace hytrack
