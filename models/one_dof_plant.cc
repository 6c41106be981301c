#include "hytrack/models/one_dof_plant.h"

#include <stdexcept>
#include <utility>

#include "hytrack/models/validation.h"

namespace hytrack {

OneDofPlant::OneDofPlant(std::shared_ptr<const Force> force, double restitution)
    : force_(std::move(force)), restitution_(restitution) {
  if (!force_) throw std::invalid_argument("OneDofPlant::force = null. Violated constraint: a force.");
  std::string error;
  if (!CheckInHalfOpen("OneDofPlant", "restitution", restitution_, 0.0, 1.0, &error)) {
    throw std::invalid_argument(error);
  }
}

void OneDofPlant::CalcMassMatrix(const ConstVectorRef& /*q*/, Eigen::MatrixXd* M) const {
  M->setIdentity(1, 1);
}

void OneDofPlant::CalcBiasTerm(double t, const ConstVectorRef& q, const ConstVectorRef& v, Eigen::VectorXd* h) const {
  CalcBiasTermOnPiece(t, q, v, Piece(t, NextBreakpoint(t)), h);
}

void OneDofPlant::CalcBiasTermOnPiece(double t, const ConstVectorRef& q, const ConstVectorRef& v, int piece,
                                      Eigen::VectorXd* h) const {
  h->resize(1);
  (*h)(0) = -force_->Value(t, q(0), v(0), piece);  // (1a): ẍ = f + u
}

void OneDofPlant::CalcGapJacobian(const ConstVectorRef& /*q*/, Eigen::RowVectorXd* W) const {
  W->setOnes(1);
}

std::string OneDofPlant::Describe() const {
  return "plant (1): " + force_->Describe() + ", restitution " + FormatShortest(restitution_);
}

}  // namespace hytrack
