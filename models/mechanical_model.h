#pragma once

/// @file
/// A mechanical system with n degrees of freedom and one unilateral constraint (literature.md,
/// Brogliato): M(q) v̇ + h(t, q, v) = B(q) u + W(q)ᵀ λ, g_N(q) ≥ 0, W = ∂g_N/∂q (a row), normal
/// velocity γ = W v. The paper's plant (1) is the case n = 1, M = 1, h = −f, B = 1, g_N = q
/// (OneDofPlant). The names follow the rigid-body libraries (Drake's CalcMassMatrix,
/// CalcBiasTerm; KDL's JntToMass, JntToCoriolis, JntToGravity): inputs as Eigen::Ref (a
/// fixed-size vector binds without a copy), outputs through pointers, no state kept, so one
/// model can serve several threads.

#include <string>

#include <Eigen/Core>

namespace hytrack {

/// A read-only view of a vector: binds to an Eigen::VectorXd, a fixed-size vector or a Map
/// without copying.
using ConstVectorRef = Eigen::Ref<const Eigen::VectorXd>;

/// The interface every model implements (OneDofPlant, LinearMechanicalModel, PlanarArm,
/// UrdfArm, ExpressionMechanicalModel, CallableMechanicalModel). Implementations are
/// stateless and thread-safe (const).
class MechanicalModel {
 public:
  virtual ~MechanicalModel() = default;

  /// n, the number of generalised coordinates q (and velocities v).
  virtual int num_dofs() const = 0;

  /// The number of inputs u; n (fully actuated) by default.
  virtual int num_inputs() const { return num_dofs(); }

  /// M(q), symmetric positive definite, written into `M` (n × n).
  virtual void CalcMassMatrix(const ConstVectorRef& q, Eigen::MatrixXd* M) const = 0;

  /// h(t, q, v): every generalised force that is not an input or the contact force, moved to the
  /// left-hand side (Coriolis and centrifugal terms, gravity, springs, dampers, a constant
  /// load), written into `h` (n).
  virtual void CalcBiasTerm(double t, const ConstVectorRef& q, const ConstVectorRef& v,
                            Eigen::VectorXd* h) const = 0;

  /// h on one smooth piece in t: a model whose h jumps at isolated times (a 1-DOF
  /// force with breakpoints, PlantMechanicalModel) is smooth on each piece between consecutive
  /// breakpoints and extends each piece smoothly past them, as Force requires. The simulator
  /// freezes the piece on each segment (FrozenPieceModel) and stops at every breakpoint. The
  /// default: a model without breakpoints, whose h on any piece is CalcBiasTerm.
  virtual void CalcBiasTermOnPiece(double t, const ConstVectorRef& q, const ConstVectorRef& v, int /*piece*/,
                                   Eigen::VectorXd* h) const {
    CalcBiasTerm(t, q, v, h);
  }
  /// The piece that holds on the open interval (t_begin, t_end) between two breakpoints; 0 by
  /// default.
  virtual int Piece(double /*t_begin*/, double /*t_end*/) const { return 0; }
  /// The smallest breakpoint strictly greater than t; +infinity by default.
  virtual double NextBreakpoint(double t) const;

  /// B(q) (n × num_inputs()); the identity by default.
  virtual void CalcInputMatrix(const ConstVectorRef& q, Eigen::MatrixXd* B) const;

  /// g_N(q): the gap, ≥ 0 off the constraint's interior [m].
  virtual double CalcGap(const ConstVectorRef& q) const = 0;

  /// W(q) = ∂g_N/∂q (1 × n).
  virtual void CalcGapJacobian(const ConstVectorRef& q, Eigen::RowVectorXd* W) const = 0;

  /// Ẇ(q, v) v = vᵀ (∂²g_N/∂q²) v, the part of the normal acceleration γ̇ = W v̇ + Ẇ v that
  /// does not depend on v̇.
  virtual double CalcGapBias(const ConstVectorRef& q, const ConstVectorRef& v) const = 0;

  /// Newton's restitution coefficient ε ∈ (0, 1] of the impacts.
  virtual double restitution() const = 0;

  /// True when M, B and W are constant and h is affine in (q, v) and constant in t, so that the
  /// flow between events is affine (the exact integrator applies).
  virtual bool IsAffine() const { return false; }

  /// Structure the simulator exploits: it asks once per run and then caches M (and its
  /// factor), skips B, or caches W and takes Ẇv = 0. Each default follows IsAffine(), whose
  /// models have all three; a model may declare more (a rigid body's M is constant in a
  /// Cartesian frame).
  /// M(q) is the same matrix for every q.
  virtual bool HasConstantMassMatrix() const { return IsAffine(); }
  /// B(q) is the n × n identity (fully actuated, u acts on each coordinate): true when the
  /// model keeps CalcInputMatrix's default. A model that overrides CalcInputMatrix or
  /// num_inputs overrides this too.
  virtual bool HasIdentityInputMatrix() const { return num_inputs() == num_dofs(); }
  /// W(q) is the same row for every q, so Ẇv = 0 (a plane constraint in the coordinates).
  virtual bool HasLinearConstraint() const { return IsAffine(); }

  /// The unit of q_i for figures and reports ("m", "rad"); v_i is in that unit per second.
  /// Empty (the default) when the model does not say.
  virtual std::string CoordinateUnit(int /*i*/) const { return ""; }

  /// One line for reports, e.g. "planar_arm(l1 = 0.5, l2 = 0.5, m1 = 1, m2 = 1)".
  virtual std::string Describe() const = 0;
};

/// W(q) of `model` by central differences of CalcGap (step 1e-6 relative; about 1e-9 accurate
/// for a smooth g_N): for models that give g_N alone.
Eigen::RowVectorXd NumericGapJacobian(const MechanicalModel& model, const Eigen::VectorXd& q);

/// Ẇ(q, v) v = d/ds [W(q + s v)] v at s = 0 by a central difference of CalcGapJacobian.
double NumericGapBias(const MechanicalModel& model, const Eigen::VectorXd& q, const Eigen::VectorXd& v);

/// Whether the model's CalcGapJacobian is the derivative of its CalcGap: compared with
/// NumericGapJacobian at q = 0 and at 8 seeded random states in [−2, 2]ⁿ, to 1e-5 relative.
/// False with "component i: at q = […] W is …, the central difference of g_N …" otherwise.
bool GapJacobianIsTheDerivative(const MechanicalModel& model, int* component, std::string* error);

}  // namespace hytrack
