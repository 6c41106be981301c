#pragma once

/// @file
/// The interface of tracking laws for n-DOF MechanicalModels (issue 21, switched laws issue 22).

#include <limits>
#include <string>

#include <Eigen/Core>

#include "hytrack/models/mechanical_model.h"

namespace hytrack {

/// What the n-DOF simulator tells a law about the impacts so far (the n-DOF ImpactHistory).
struct MechanicalImpactHistory {
  int reference_jumps = 0;  ///< j_r
  int plant_jumps = 0;      ///< j_x
  double last_plant_impact = -std::numeric_limits<double>::infinity();
  double previous_plant_impact = -std::numeric_limits<double>::infinity();

  void AddPlantImpact(double t) {
    previous_plant_impact = last_plant_impact;
    last_plant_impact = t;
    ++plant_jumps;
  }
};

/// The plant's state and its model terms at (t, x), computed once per evaluation by the
/// simulator and shared with the law (computed-torque laws need M and h, as the flow does).
struct PlantTerms {
  Eigen::VectorXd q, v;  ///< x = (q, v)
  Eigen::MatrixXd M;     ///< M(q)
  Eigen::VectorXd h;     ///< h(t, q, v)
  /// The impacts so far (the simulator's; null outside a run).
  const MechanicalImpactHistory* history = nullptr;
};

/// A tracking law u(t, r, x) for an n-DOF model; stateless and thread-safe.
class MechanicalTrackingLaw {
 public:
  virtual ~MechanicalTrackingLaw() = default;
  virtual std::string Name() const = 0;
  /// u (num_inputs) at time t for the reference (r_q, r_v) with acceleration r_a and the
  /// plant x with its terms.
  virtual Eigen::VectorXd Control(const MechanicalModel& model, double t, const Eigen::VectorXd& r_q,
                                  const Eigen::VectorXd& r_v, const Eigen::VectorXd& r_a,
                                  const PlantTerms& x) const = 0;
  /// True when u is affine in (r_q, r_v, r_a, x_q, x_v) and does not depend on t whenever the
  /// model is affine (MechanicalModel::IsAffine: constant M, h affine): then the closed loop is
  /// affine and SimulatorOptions::method = affine applies.
  virtual bool IsAffine() const { return false; }

  // Switched laws (issue 22): the mode is a function of the signs of NumSwitchingFunctions()
  // switching functions of (t, r, x), which the simulator watches as root functions, and
  // re-selects at every crossing and every jump. One mode by default.

  virtual int NumSwitchingFunctions() const { return 0; }
  /// s_i(t, r, x), i < NumSwitchingFunctions().
  virtual void SwitchingFunctions(const MechanicalModel& /*model*/, double /*t*/, const Eigen::VectorXd& /*r_q*/,
                                  const Eigen::VectorXd& /*r_v*/, const Eigen::VectorXd& /*x_q*/,
                                  const Eigen::VectorXd& /*x_v*/, double* /*s*/) const {}
  /// ṡ_i along a motion with reference velocity/acceleration (r_v, r_a) and plant (x_v, x_a);
  /// false when the law cannot give them (then no sliding motion is continued on its surfaces).
  virtual bool SwitchingRates(const MechanicalModel& /*model*/, double /*t*/, const Eigen::VectorXd& /*r_q*/,
                              const Eigen::VectorXd& /*r_v*/, const Eigen::VectorXd& /*r_a*/,
                              const Eigen::VectorXd& /*x_q*/, const Eigen::VectorXd& /*x_v*/,
                              const Eigen::VectorXd& /*x_a*/, double* /*s_dot*/) const {
    return false;
  }
  /// The mode for the signs (+1: s_i ≥ 0, −1: s_i < 0) of the switching functions.
  virtual int ModeFromSigns(const int* /*signs*/) const { return 0; }
  /// The mode for the signs when the law is in mode `current` (−1 at the start, before it has
  /// one), as TrackingController::NextMode: a law with memory (hysteresis) overrides it. The
  /// simulator calls it wherever it selects a mode; the default is ModeFromSigns().
  virtual int NextMode(const int* signs, int /*current*/) const { return ModeFromSigns(signs); }
  /// u in mode `mode` (Control() for a law of one mode).
  virtual Eigen::VectorXd ControlInMode(const MechanicalModel& model, double t, const Eigen::VectorXd& r_q,
                                        const Eigen::VectorXd& r_v, const Eigen::VectorXd& r_a, const PlantTerms& x,
                                        int /*mode*/) const {
    return Control(model, t, r_q, r_v, r_a, x);
  }
  /// A law whose mode follows the impact history (reference spreading) instead of switching
  /// functions, as TrackingController::UsesImpactHistory() for 1-DOF: the simulator takes the
  /// mode from HistoryMode() at t0, after every impact, at samples and at NextHistoryTime().
  virtual bool UsesImpactHistory() const { return false; }
  virtual int HistoryMode(double /*t*/, const MechanicalImpactHistory& /*history*/) const { return 0; }
  virtual double NextHistoryTime(double /*t*/, const MechanicalImpactHistory& /*history*/) const {
    return std::numeric_limits<double>::infinity();
  }

  /// The law's Lyapunov function in `mode` (Theorem 2's V, monitored along runs), or NaN when it
  /// has none (PD).
  virtual double Lyapunov(const MechanicalModel& /*model*/, double /*t*/, const Eigen::VectorXd& /*r_q*/,
                          const Eigen::VectorXd& /*r_v*/, const Eigen::VectorXd& /*x_q*/, const Eigen::VectorXd& /*x_v*/,
                          int /*mode*/) const {
    return std::numeric_limits<double>::quiet_NaN();
  }
};

}  // namespace hytrack
