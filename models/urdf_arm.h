#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hytrack/models/mechanical_model.h"

namespace hytrack {

/// What UrdfArm reads from a URDF file and where its constraint is.
struct UrdfArmOptions {
  std::string path;         ///< the URDF file
  std::string base_link;    ///< the chain's base; empty: the URDF's root link
  std::string tip_link;     ///< the chain's last link (its joints are the DOFs), required
  /// The constraint: coordinate `axis` (0 x, 1 y, 2 z of the base frame) of the origin of
  /// `constraint_link`'s frame, minus `offset`: g_N = p_axis − offset ≥ 0 (e.g. the tool's height
  /// above a table at z = offset). Empty link: the tip link.
  std::string constraint_link;
  int axis = 2;
  double offset = 0.0;
  Eigen::Vector3d gravity = Eigen::Vector3d(0.0, 0.0, -9.81);  ///< in the base frame [m/s²]
  double restitution = 0.7;  ///< ε ∈ (0, 1]

  /// A path, a tip link, axis ∈ {0, 1, 2}, finite numbers, ε ∈ (0, 1].
  bool IsValid(std::string* error) const;
};

/// A user's serial arm from its URDF file (urdfdom) with its dynamics from Orocos KDL: M(q)
/// from ChainDynParam::JntToMass, h = JntToCoriolis + JntToGravity, the constraint point's
/// position from ChainFkSolverPos_recursive, W from ChainJntToJacSolver and Ẇv from
/// ChainJntToJacDotSolver. The URDF's links become KDL segments as ROS's kdl_parser builds them
/// (a joint at its origin in the parent frame, the link's inertia about its centre of mass
/// moved to the link frame). Revolute, continuous and prismatic joints are DOFs; fixed joints
/// are not. Fully actuated (B = I).
class UrdfArm final : public MechanicalModel {
 public:
  /// @throws std::invalid_argument when the options are not valid, the file does not parse, a
  ///         named link does not exist, the constraint link is not on the chain or the chain has
  ///         no joint (each message names the file and the link).
  explicit UrdfArm(const UrdfArmOptions& options);
  ~UrdfArm() override;

  int num_dofs() const override;
  void CalcMassMatrix(const ConstVectorRef& q, Eigen::MatrixXd* M) const override;
  void CalcBiasTerm(double t, const ConstVectorRef& q, const ConstVectorRef& v, Eigen::VectorXd* h) const override;
  double CalcGap(const ConstVectorRef& q) const override;
  void CalcGapJacobian(const ConstVectorRef& q, Eigen::RowVectorXd* W) const override;
  double CalcGapBias(const ConstVectorRef& q, const ConstVectorRef& v) const override;
  double restitution() const override { return options_.restitution; }
  /// rad for a revolute or continuous joint, m for a prismatic one.
  std::string CoordinateUnit(int i) const override;
  std::string Describe() const override;

  const UrdfArmOptions& options() const { return options_; }
  /// The robot's name in the URDF.
  const std::string& robot() const;
  /// The names of the joints that are the coordinates q1…qn, base to tip.
  std::vector<std::string> JointNames() const;

 private:
  struct Kdl;  // the chains and solvers (KDL types stay out of this header)
  UrdfArmOptions options_;
  std::unique_ptr<Kdl> kdl_;
};

}  // namespace hytrack
