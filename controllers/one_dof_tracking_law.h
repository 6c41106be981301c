#pragma once

/// @file
/// A 1-DOF TrackingController as a MechanicalTrackingLaw for the plant (1) as the n = 1 model
/// (issue 21): every 1-DOF law (PD, (12), the mirror law, expression and Python laws, a user's
/// law with memory) reaches MechanicalSimulator.

#include <memory>
#include <string>

#include "hytrack/controllers/mechanical_tracking_law.h"
#include "hytrack/controllers/tracking_controller.h"

namespace hytrack {

/// Runs `law` on a model with n = 1 and M = 1 (PlantMechanicalModel): the state r = (r_q, r_v),
/// x = (x_q, x_v); the terms of (1) are f(t, x) = −h(t, x), f(t, r) = −h(t, r) from the model
/// (on the segment's piece) and u_ff = r̈ − f(t, r), the feedforward under which the reference
/// moves (for the paper's closed form (15), (14)'s value). The switching functions, their rates,
/// the modes with the law's memory (NextMode) and u are the law's. A law that reads the impact
/// history (reference spreading) is refused: its 1-DOF extended references are 1-DOF tables.
class OneDofTrackingLaw final : public MechanicalTrackingLaw {
 public:
  /// @throws std::invalid_argument when `law` is null or uses the impact history.
  explicit OneDofTrackingLaw(std::shared_ptr<const TrackingController> law);

  std::string Name() const override { return law_->Name(); }
  /// @throws std::invalid_argument when the model is not n = 1 with M = 1.
  Eigen::VectorXd Control(const MechanicalModel& model, double t, const Eigen::VectorXd& r_q, const Eigen::VectorXd& r_v,
                          const Eigen::VectorXd& r_a, const PlantTerms& x) const override;
  Eigen::VectorXd ControlInMode(const MechanicalModel& model, double t, const Eigen::VectorXd& r_q,
                                const Eigen::VectorXd& r_v, const Eigen::VectorXd& r_a, const PlantTerms& x,
                                int mode) const override;
  bool IsAffine() const override { return law_->IsAffine(); }
  int NumSwitchingFunctions() const override { return law_->NumSwitchingFunctions(); }
  void SwitchingFunctions(const MechanicalModel& model, double t, const Eigen::VectorXd& r_q, const Eigen::VectorXd& r_v,
                          const Eigen::VectorXd& x_q, const Eigen::VectorXd& x_v, double* s) const override;
  bool SwitchingRates(const MechanicalModel& model, double t, const Eigen::VectorXd& r_q, const Eigen::VectorXd& r_v,
                      const Eigen::VectorXd& r_a, const Eigen::VectorXd& x_q, const Eigen::VectorXd& x_v,
                      const Eigen::VectorXd& x_a, double* s_dot) const override;
  int ModeFromSigns(const int* signs) const override { return law_->ModeFromSigns(signs); }
  int NextMode(const int* signs, int current) const override { return law_->NextMode(signs, current); }

 private:
  std::shared_ptr<const TrackingController> law_;
};

}  // namespace hytrack
