#pragma once

/// @file
/// Newton's frictionless impact law and the contact force of persistent contact for one
/// unilateral constraint in n DOF (literature.md). For n = 1, M = 1, W = 1 they are the paper's
/// (1b) and (2).

#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "hytrack/models/mechanical_model.h"

namespace hytrack {

/// What an impact at (q, v⁻) does.
struct ImpactOutcome {
  Eigen::VectorXd v_post;          ///< v⁺ = v⁻ − (1 + ε) M⁻¹Wᵀ (W M⁻¹Wᵀ)⁻¹ W v⁻
  double normal_velocity_pre = 0.0;   ///< γ⁻ = W v⁻ (< 0 for an impact)
  double normal_velocity_post = 0.0;  ///< γ⁺ = W v⁺ = −ε γ⁻
  double impulse = 0.0;               ///< Λ = −(1 + ε) γ⁻ / (W M⁻¹Wᵀ), the normal impulse (≥ 0)
  double energy_loss = 0.0;           ///< T⁻ − T⁺ = (1 − ε²) γ⁻² / (2 W M⁻¹Wᵀ) [J]
};

/// The generalised Newton impact law: the normal velocity W v is reversed and scaled by ε, the
/// motion M-orthogonal to M⁻¹Wᵀ is kept. @throws std::invalid_argument when M is not symmetric
/// positive definite or W vanishes at q (|W| ≤ 1e-12; messages name the state).
ImpactOutcome ApplyImpactLaw(const MechanicalModel& model, const Eigen::VectorXd& q,
                             const Eigen::VectorXd& v_pre, double restitution);

/// The contact force of persistent contact (g_N = 0, W v = 0) that keeps γ̇ = 0:
/// λ = −(W M⁻¹Wᵀ)⁻¹ (W M⁻¹(B u − h) + Ẇ v). Contact holds while λ ≥ 0; lift-off when it falls
/// to zero. For n = 1, M = 1, W = 1 it is −(f + u), the paper's (2).
double ContactForce(const MechanicalModel& model, double t, const Eigen::VectorXd& q,
                    const Eigen::VectorXd& v, const Eigen::VectorXd& u);

/// v̇ of the free flow, M⁻¹(B u − h), or of persistent contact, M⁻¹(B u − h + Wᵀ λ) with λ from
/// ContactForce() (`in_contact`). @throws std::invalid_argument when M is not positive definite.
Eigen::VectorXd Acceleration(const MechanicalModel& model, double t, const Eigen::VectorXd& q,
                             const Eigen::VectorXd& v, const Eigen::VectorXd& u, bool in_contact,
                             double* lambda = nullptr);

/// The storage Acceleration() works in, kept by a caller that evaluates it at every right-hand
/// side so that nothing is allocated after the first call.
struct AccelerationWorkspace {
  Eigen::MatrixXd M, B;
  Eigen::LLT<Eigen::MatrixXd> llt;
  Eigen::VectorXd h, force;
};

/// Acceleration() into *a, in `workspace`: the same numbers, without allocations once the
/// workspace and *a have their sizes.
void Acceleration(const MechanicalModel& model, double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                  const Eigen::VectorXd& u, bool in_contact, double* lambda, AccelerationWorkspace* workspace,
                  Eigen::VectorXd* a);

/// Kinetic energy ½ vᵀ M(q) v [J].
double KineticEnergy(const MechanicalModel& model, const Eigen::VectorXd& q, const Eigen::VectorXd& v);

/// False, with a message naming `where`, when M is not symmetric (to 1e-10 relative) or not
/// positive definite (Cholesky).
bool CheckMassMatrix(const Eigen::MatrixXd& M, const std::string& where, std::string* error);

/// Moves q onto the constraint (Newton steps along Wᵀ, to |g_N| ≤ 1e-14) and v into it (W v ≤ 0,
/// by flipping it): a state just before an impact, for the numerical checks of jump conditions.
void ProjectToImpactState(const MechanicalModel& model, Eigen::VectorXd* q, Eigen::VectorXd* v);

}  // namespace hytrack
