#pragma once

/// @file
/// The 1-DOF plant (1) as the n = 1 case of MechanicalModel (issue 21, item 1).

#include <memory>
#include <string>

#include "hytrack/models/mechanical_model.h"
#include "hytrack/models/plant.h"

namespace hytrack {

/// M = 1, h(t, q, v) = −f(t, q, v), B = 1, g_N = q, W = 1, Ẇv = 0 and the plant's ε: the
/// plant (1)–(3) with its force f, so that every 1-DOF plant reaches MechanicalSimulator. The
/// force's pieces are the model's (MechanicalModel::Piece, NextBreakpoint, CalcBiasTermOnPiece);
/// CalcBiasTerm(t, …) evaluates f on the piece that holds just after t.
class PlantMechanicalModel final : public MechanicalModel {
 public:
  /// @throws std::invalid_argument when `plant` is null.
  explicit PlantMechanicalModel(std::shared_ptr<const Plant> plant);

  int num_dofs() const override { return 1; }
  void CalcMassMatrix(const Eigen::VectorXd& q, Eigen::MatrixXd* M) const override;
  void CalcBiasTerm(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v, Eigen::VectorXd* h) const override;
  void CalcBiasTermOnPiece(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v, int piece,
                           Eigen::VectorXd* h) const override;
  int Piece(double t_begin, double t_end) const override { return plant_->force().Piece(t_begin, t_end); }
  double NextBreakpoint(double t) const override { return plant_->force().NextBreakpoint(t); }
  double CalcGap(const Eigen::VectorXd& q) const override { return q(0); }
  void CalcGapJacobian(const Eigen::VectorXd& q, Eigen::RowVectorXd* W) const override;
  double CalcGapBias(const Eigen::VectorXd& /*q*/, const Eigen::VectorXd& /*v*/) const override { return 0.0; }
  double restitution() const override { return plant_->restitution(); }
  bool IsAffine() const override { return plant_->force().IsAffine(); }
  std::string Describe() const override;

 private:
  std::shared_ptr<const Plant> plant_;
};

}  // namespace hytrack
