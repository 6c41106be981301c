#pragma once

/// @file
/// The switching law (12) and the mirror law of [11], for a model of any n with one unilateral
/// constraint (the derivation for n > 1 is in docs/theory/n-dof.md). The law tracks, in
/// computed-torque form, one of three targets chosen by the state:
///
///   mode a:  r                (the copies are on the same side of their impacts)
///   mode b:  G_ε⁻¹(r)         (the reference has jumped, the plant not yet: its pre-image)
///   mode c:  G_ε(r)           (the plant has jumped, the reference not yet: its image)
///
/// with G_ε the linear extension of the impact map (ImpactLinearization) and ε the law's own
/// restitution (1 for the mirror law), u = M(x)(ã − K_p(x_q − q̃) − K_d(x_v − ṽ)) + h(t, x) for
/// the target (q̃, ṽ, ã), so that its error obeys ë + K_d ė + K_p e = 0 exactly between events
/// (fully actuated, B = I). The Lyapunov functions are (11):
///
///   V_a = |x − r|²_P,   V_b = |x − G_ε⁻¹ r|²_P,   V_c = |G_ε⁻¹ x − r|²_P,
///
/// and the switching rule is (12)'s with r2 replaced by the reference's normal velocity
/// γ_r = W* r_v: mode b when γ_r ≥ 0 and V_b < V_a, mode c when γ_r < 0 and V_c < V_a, else a.
/// Switching functions: s_0 = γ_r, s_1 = V_b − V_a, s_2 = V_c − V_a.
///
/// For n = 1 (M = 1, W = 1, q* = 0) G_ε(x) = −ε x, so that the modes are (12)'s three cases:
///   a: u = −f(t,x) + (u_ff + f(t,r)) − K(x − r)
///   b: u = −f(t,x) − (1/ε)(u_ff + f(t,r)) − K(x + r/ε)        [printed: −(u_ff + f(t,r))]
///   c: u = −f(t,x) − ε(u_ff + f(t,r)) − K(x + εr)
/// Case b's feedforward is corrected: with the printed −(u_ff + f(t, r)) the error
/// e_b = x + r/ε keeps the residual (1/ε − 1)(u_ff + f(t, r)) in ë_b, which violates (10d) for
/// ε < 1 (docs/deviations.md); ModeBFeedforward::kPrinted keeps it for
/// reproducing the printed text (for n > 1: the mirror map's target acceleration Π₁ r̈).
///
/// Across a jump the tracked error is continuous when the jump is G_ε (V_b⁺ = V_a⁻ at a
/// reference impact, V_c⁺ = V_a⁻ at a plant impact), and V_a⁺ = |Ĝ e|²_P with Ĝ = I₂ ⊗ Π_ε
/// after the second impact: V does not rise when ĜᵀPĜ ⪯ P. For scalar gains and P = P₂ ⊗ M*
/// (KroneckerP) that holds for every ε ≤ 1, and the flow condition is the 1-DOF LMI (13) for
/// P₂: Theorem 2's conditions carry over exactly to a `linear` model. For a model whose M or W
/// vary (the arm), G_ε is exact only at q*; CheckMechanicalTheoremTwo checks the rest
/// numerically.

#include <string>

#include <Eigen/Core>

#include "hytrack/controllers/controller_gains.h"
#include "hytrack/controllers/impact_linearization.h"
#include "hytrack/controllers/tracking_law.h"

namespace hytrack {

/// Which target acceleration case b of (12) uses.
enum class ModeBFeedforward {
  /// G_ε⁻¹'s, −(1/ε)(u_ff + f(t, r)) for n = 1: e_b obeys ë_b = −K_p e_b − K_d ė_b, as
  /// Theorem 2 needs (default).
  kCorrected,
  /// The mirror map's, −(u_ff + f(t, r)) for n = 1, as printed in (12).
  kPrinted,
};

class DissipativeTrackingLaw final : public TrackingLaw {
 public:
  enum Mode { kModeA = 0, kModeB = 1, kModeC = 2 };

  /// `kp`, `kd`: n × n; `P`: 2n × 2n symmetric positive definite; ε ∈ (0, 1] the law's
  /// restitution; `impact` the linearisation (ImpactLinearization::At at the reference's impact
  /// configuration). @throws std::invalid_argument naming the argument that is not valid.
  DissipativeTrackingLaw(Eigen::MatrixXd kp, Eigen::MatrixXd kd, Eigen::MatrixXd P, double restitution,
                         ImpactLinearization impact, std::string name = "dissipative",
                         ModeBFeedforward mode_b = ModeBFeedforward::kCorrected);
  /// The gains' K_p, K_d, P and ε, linearised at `impact`.
  DissipativeTrackingLaw(const ControllerGains& gains, ImpactLinearization impact, std::string name = "dissipative",
                         ModeBFeedforward mode_b = ModeBFeedforward::kCorrected);

  /// P₂ ⊗ M*: the n-DOF P for scalar gains under which Theorem 2's conditions hold whenever the
  /// 1-DOF P₂ satisfies them (docs/theory/n-dof.md).
  static Eigen::MatrixXd KroneckerP(const Eigen::Matrix2d& p2, const Eigen::MatrixXd& m_star);

  std::string Name() const override { return name_; }
  double Restitution() const override { return restitution_; }
  bool IsAffine() const override { return true; }
  bool RequiresTheoremTwo() const override { return true; }
  int NumSwitchingFunctions() const override { return 3; }
  void SwitchingFunctions(const LawInput& in, double* s) const override;
  /// ṡ_0 = W* r̈, ṡ_1 = V̇_b − V̇_a, ṡ_2 = V̇_c − V̇_a with V̇ = 2 eᵀP ė of each error.
  bool SwitchingRates(const LawInput& in, const ConstVectorRef& a, double* s_dot) const override;
  bool SwitchingValuesAndRates(const LawInput& in, const ConstVectorRef& a, double* s, double* s_dot) const override;
  bool SwitchingFunctionsReadTerms() const override { return false; }  // (r, x) only
  /// (12): ties V_a = V_b (or V_c) and γ_r = 0 go to the first case, as printed.
  int ModeFromSigns(const int* signs) const override;
  /// s_0 always; s_1 while γ_r ≥ 0 and s_2 while γ_r < 0 (the other cannot change the mode).
  bool Watches(int i, const int* signs) const override;
  void Control(const LawInput& in, int mode, Eigen::Ref<Eigen::VectorXd> u) const override;
  /// V of `mode`: V_a, V_b or V_c.
  double Lyapunov(const LawInput& in, int mode) const override;

  /// V_a, V_b, V_c at (r, x).
  Eigen::Vector3d LyapunovFunctions(const ConstVectorRef& r_q, const ConstVectorRef& r_v, const ConstVectorRef& x_q,
                                    const ConstVectorRef& x_v) const;
  /// Theorem 2's V (the form the proof in [24] gives for small d_ε): min(V_a, V_b) when
  /// γ_r ≥ 0 and min(V_a, V_c) when γ_r < 0.
  double TheoremTwoLyapunov(const ConstVectorRef& r_q, const ConstVectorRef& r_v, const ConstVectorRef& x_q,
                            const ConstVectorRef& x_v) const;
  /// The target (q̃, ṽ, ã) of `mode` for the reference (r_q, r_v, r_a).
  void Target(int mode, const ConstVectorRef& r_q, const ConstVectorRef& r_v, const ConstVectorRef& r_a,
              Eigen::VectorXd* q, Eigen::VectorXd* v, Eigen::VectorXd* a) const;

  const Eigen::MatrixXd& kp() const { return kp_; }
  const Eigen::MatrixXd& kd() const { return kd_; }
  const Eigen::MatrixXd& P() const { return P_; }
  const ImpactLinearization& impact() const { return impact_; }
  ModeBFeedforward mode_b_feedforward() const { return mode_b_; }

 private:
  // V_a, V_b, V_c for n = 1.
  Eigen::Vector3d ScalarLyapunov(double rq, double rv, double xq, double xv) const;

  Eigen::MatrixXd kp_, kd_, P_;
  double restitution_;
  ImpactLinearization impact_;
  std::string name_;
  ModeBFeedforward mode_b_;
  Eigen::MatrixXd pi_, pi_inverse_, pi_b_;  // Π_ε, Π_ε⁻¹, and case b's acceleration map
  // n = 1: the same maps as scalars (q*, W*, Π_ε, Π_ε⁻¹, Π_b) and P as a 2 × 2 matrix.
  bool scalar_ = false;
  double q_star_ = 0.0, w_star_ = 1.0, pi1_ = 0.0, pi1_inverse_ = 0.0, pi1_b_ = 0.0;
  Eigen::Matrix2d p2_ = Eigen::Matrix2d::Zero();
};

}  // namespace hytrack
