#pragma once

/// @file
/// A MechanicalModel seen on one piece of its h (MechanicalModel::CalcBiasTermOnPiece): what a
/// simulator hands to its laws and its impact law during a segment, so that every h evaluated
/// there is the segment's piece, also at the segment's end and slightly beyond it.

#include <string>

#include "hytrack/models/mechanical_model.h"

namespace hytrack {

/// Forwards every call to `model`, with CalcBiasTerm on the piece set by set_piece(). Not
/// thread-safe to re-piece while another thread evaluates it: one view per run.
class FrozenPieceModel final : public MechanicalModel {
 public:
  /// `model` must outlive the view.
  explicit FrozenPieceModel(const MechanicalModel& model) : model_(model) {}

  void set_piece(int piece) { piece_ = piece; }
  int piece() const { return piece_; }
  const MechanicalModel& model() const { return model_; }

  int num_dofs() const override { return model_.num_dofs(); }
  int num_inputs() const override { return model_.num_inputs(); }
  void CalcMassMatrix(const ConstVectorRef& q, Eigen::MatrixXd* M) const override { model_.CalcMassMatrix(q, M); }
  void CalcBiasTerm(double t, const ConstVectorRef& q, const ConstVectorRef& v, Eigen::VectorXd* h) const override {
    model_.CalcBiasTermOnPiece(t, q, v, piece_, h);
  }
  void CalcBiasTermOnPiece(double t, const ConstVectorRef& q, const ConstVectorRef& v, int piece,
                           Eigen::VectorXd* h) const override {
    model_.CalcBiasTermOnPiece(t, q, v, piece, h);
  }
  int Piece(double t_begin, double t_end) const override { return model_.Piece(t_begin, t_end); }
  double NextBreakpoint(double t) const override { return model_.NextBreakpoint(t); }
  void CalcInputMatrix(const ConstVectorRef& q, Eigen::MatrixXd* B) const override { model_.CalcInputMatrix(q, B); }
  double CalcGap(const ConstVectorRef& q) const override { return model_.CalcGap(q); }
  void CalcGapJacobian(const ConstVectorRef& q, Eigen::RowVectorXd* W) const override { model_.CalcGapJacobian(q, W); }
  double CalcGapBias(const ConstVectorRef& q, const ConstVectorRef& v) const override {
    return model_.CalcGapBias(q, v);
  }
  double restitution() const override { return model_.restitution(); }
  bool IsAffine() const override { return model_.IsAffine(); }
  bool HasConstantMassMatrix() const override { return model_.HasConstantMassMatrix(); }
  bool HasIdentityInputMatrix() const override { return model_.HasIdentityInputMatrix(); }
  bool HasLinearConstraint() const override { return model_.HasLinearConstraint(); }
  std::string CoordinateUnit(int i) const override { return model_.CoordinateUnit(i); }
  std::string Describe() const override { return model_.Describe(); }

 private:
  const MechanicalModel& model_;
  int piece_ = 0;
};

}  // namespace hytrack
