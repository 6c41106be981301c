#include "hytrack/models/plant_mechanical_model.h"

#include <cmath>
#include <stdexcept>

#include "hytrack/models/validation.h"

namespace hytrack {

PlantMechanicalModel::PlantMechanicalModel(std::shared_ptr<const Plant> plant) : plant_(std::move(plant)) {
  if (!plant_) throw std::invalid_argument("PlantMechanicalModel: plant = null. Violated constraint: a plant.");
}

void PlantMechanicalModel::CalcMassMatrix(const Eigen::VectorXd& /*q*/, Eigen::MatrixXd* M) const {
  *M = Eigen::MatrixXd::Identity(1, 1);
}

void PlantMechanicalModel::CalcBiasTerm(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                        Eigen::VectorXd* h) const {
  CalcBiasTermOnPiece(t, q, v, Piece(t, NextBreakpoint(t)), h);
}

void PlantMechanicalModel::CalcBiasTermOnPiece(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v, int piece,
                                               Eigen::VectorXd* h) const {
  *h = Eigen::VectorXd::Constant(1, -plant_->force().Value(t, q(0), v(0), piece));  // (1a): ẍ = f + u
}

void PlantMechanicalModel::CalcGapJacobian(const Eigen::VectorXd& /*q*/, Eigen::RowVectorXd* W) const {
  *W = Eigen::RowVectorXd::Ones(1);
}

std::string PlantMechanicalModel::Describe() const {
  return "plant (1): f = " + plant_->force().Describe() + ", restitution " + FormatShortest(plant_->restitution());
}

}  // namespace hytrack
