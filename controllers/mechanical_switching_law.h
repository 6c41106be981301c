#pragma once

/// @file
/// The paper's switching law (12) and the mirror law of [11] for an n-DOF model with one
/// unilateral constraint (issue 22, item 2; the derivation is in docs/n-dof.md). Both track,
/// in computed-torque form, one of three targets chosen by the state:
///
///   mode a:  r                (the copies are on the same side of their impacts)
///   mode b:  G_ε⁻¹(r)         (the reference has jumped, the plant not yet: its pre-image)
///   mode c:  G_ε(r)           (the plant has jumped, the reference not yet: its image)
///
/// with G_ε the linear extension of the impact map (ImpactLinearization) and ε the law's own
/// restitution (1 for the mirror law), u = M(x)(ã − K_p(x_q − q̃) − K_d(x_v − ṽ)) + h(t, x) for
/// the target (q̃, ṽ, ã), so that its error obeys ë + K_d ė + K_p e = 0 exactly between events
/// (fully actuated, B = I). The Lyapunov functions generalise (11):
///
///   V_a = |x − r|²_P,   V_b = |x − G_ε⁻¹ r|²_P,   V_c = |G_ε⁻¹ x − r|²_P,
///
/// and the switching rule is (12)'s with r2 replaced by the reference's normal velocity
/// γ_r = W* r_v: mode b when γ_r ≥ 0 and V_b < V_a, mode c when γ_r < 0 and V_c < V_a, else a.
/// Switching functions: s_0 = γ_r, s_1 = V_b − V_a, s_2 = V_c − V_a. For n = 1 (M = 1, W = 1,
/// q* = 0) this is DissipativeTrackingController, with the corrected mode-b feedforward.
///
/// Across a jump the tracked error is continuous when the jump is G_ε (V_b⁺ = V_a⁻ at a
/// reference impact, V_c⁺ = V_a⁻ at a plant impact), and V_a⁺ = |Ĝ e|²_P with Ĝ = I₂ ⊗ Π_ε
/// after the second impact: V does not rise when ĜᵀPĜ ⪯ P. For scalar gains and P = P₂ ⊗ M*
/// (KroneckerP) that holds for every ε ≤ 1, and the flow condition is the 1-DOF LMI (13) for
/// P₂: Theorem 2's conditions carry over exactly to a `linear` model. For a model whose M or W
/// vary (the arm), G_ε is exact only at q*; MechanicalTheoremTwo checks the rest numerically.

#include <string>

#include <Eigen/Core>

#include "hytrack/controllers/impact_linearization.h"
#include "hytrack/controllers/mechanical_tracking_law.h"

namespace hytrack {

class MechanicalSwitchingLaw final : public MechanicalTrackingLaw {
 public:
  enum Mode { kModeA = 0, kModeB = 1, kModeC = 2 };

  /// `kp`, `kd`: n × n; `P`: 2n × 2n symmetric positive definite; ε ∈ (0, 1] the law's
  /// restitution; `impact` the linearisation (ImpactLinearization::At at the reference's impact
  /// configuration). @throws std::invalid_argument naming the argument that is not valid.
  MechanicalSwitchingLaw(Eigen::MatrixXd kp, Eigen::MatrixXd kd, Eigen::MatrixXd P, double restitution,
                         ImpactLinearization impact, std::string name = "dissipative");

  /// P₂ ⊗ M*: the n-DOF P for scalar gains under which Theorem 2's conditions hold whenever the
  /// 1-DOF P₂ satisfies them (docs/n-dof.md).
  static Eigen::MatrixXd KroneckerP(const Eigen::Matrix2d& p2, const Eigen::MatrixXd& m_star);

  std::string Name() const override { return name_; }
  bool IsAffine() const override { return true; }
  int NumSwitchingFunctions() const override { return 3; }
  void SwitchingFunctions(const MechanicalModel& model, double t, const Eigen::VectorXd& r_q, const Eigen::VectorXd& r_v,
                          const Eigen::VectorXd& x_q, const Eigen::VectorXd& x_v, double* s) const override;
  /// ṡ_0 = W* r̈, ṡ_1 = V̇_b − V̇_a, ṡ_2 = V̇_c − V̇_a with V̇ = 2 eᵀP ė of each error.
  bool SwitchingRates(const MechanicalModel& model, double t, const Eigen::VectorXd& r_q, const Eigen::VectorXd& r_v,
                      const Eigen::VectorXd& r_a, const Eigen::VectorXd& x_q, const Eigen::VectorXd& x_v,
                      const Eigen::VectorXd& x_a, double* s_dot) const override;
  int ModeFromSigns(const int* signs) const override;
  /// In the mode the state selects.
  Eigen::VectorXd Control(const MechanicalModel& model, double t, const Eigen::VectorXd& r_q, const Eigen::VectorXd& r_v,
                          const Eigen::VectorXd& r_a, const PlantTerms& x) const override;
  Eigen::VectorXd ControlInMode(const MechanicalModel& model, double t, const Eigen::VectorXd& r_q,
                                const Eigen::VectorXd& r_v, const Eigen::VectorXd& r_a, const PlantTerms& x,
                                int mode) const override;
  double Lyapunov(const MechanicalModel& model, double t, const Eigen::VectorXd& r_q, const Eigen::VectorXd& r_v,
                  const Eigen::VectorXd& x_q, const Eigen::VectorXd& x_v, int mode) const override;

  /// The target (q̃, ṽ, ã) of `mode` for the reference (r_q, r_v, r_a).
  void Target(int mode, const Eigen::VectorXd& r_q, const Eigen::VectorXd& r_v, const Eigen::VectorXd& r_a,
              Eigen::VectorXd* q, Eigen::VectorXd* v, Eigen::VectorXd* a) const;
  /// V_a, V_b, V_c at (r, x).
  Eigen::Vector3d LyapunovFunctions(const Eigen::VectorXd& r_q, const Eigen::VectorXd& r_v, const Eigen::VectorXd& x_q,
                                    const Eigen::VectorXd& x_v) const;

  const Eigen::MatrixXd& kp() const { return kp_; }
  const Eigen::MatrixXd& kd() const { return kd_; }
  const Eigen::MatrixXd& P() const { return P_; }
  double restitution() const { return restitution_; }
  const ImpactLinearization& impact() const { return impact_; }

 private:
  double Norm2(const Eigen::VectorXd& e) const { return e.dot(P_ * e); }

  Eigen::MatrixXd kp_, kd_, P_;
  double restitution_;
  ImpactLinearization impact_;
  std::string name_;
  Eigen::MatrixXd pi_, pi_inverse_;  // Π_ε, Π_ε⁻¹
};

}  // namespace hytrack
