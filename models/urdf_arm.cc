#include "hytrack/models/urdf_arm.h"

#include <cmath>
#include <fstream>
#include <mutex>
#include <stdexcept>
#include <vector>

#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacdotsolver.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarrayvel.hpp>
#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include "hytrack/models/validation.h"

namespace hytrack {
namespace {

KDL::Vector ToKdl(const urdf::Vector3& v) { return KDL::Vector(v.x, v.y, v.z); }

KDL::Frame ToKdl(const urdf::Pose& p) {
  double x = 0, y = 0, z = 0, w = 1;
  p.rotation.getQuaternion(x, y, z, w);
  return KDL::Frame(KDL::Rotation::Quaternion(x, y, z, w), ToKdl(p.position));
}

// The joint as kdl_parser builds it: at its origin in the parent link's frame, its axis turned
// into that frame.
KDL::Joint ToKdl(const urdf::Joint& j) {
  const KDL::Frame origin = ToKdl(j.parent_to_joint_origin_transform);
  switch (j.type) {
    case urdf::Joint::REVOLUTE:
    case urdf::Joint::CONTINUOUS:
      return KDL::Joint(j.name, origin.p, origin.M * ToKdl(j.axis), KDL::Joint::RotAxis);
    case urdf::Joint::PRISMATIC:
      return KDL::Joint(j.name, origin.p, origin.M * ToKdl(j.axis), KDL::Joint::TransAxis);
    case urdf::Joint::FIXED:
      return KDL::Joint(j.name, KDL::Joint::None);
    default:
      throw std::invalid_argument("joint '" + j.name + "' is of a type hytrack does not take (floating or planar)");
  }
}

// The link's inertia, given about its centre of mass in the inertial frame, expressed about the
// link frame's origin in the link frame.
KDL::RigidBodyInertia ToKdl(const urdf::Inertial* i) {
  if (i == nullptr) return KDL::RigidBodyInertia::Zero();
  const KDL::Frame origin = ToKdl(i->origin);
  const KDL::RigidBodyInertia about_com(i->mass, KDL::Vector::Zero(),
                                        KDL::RotationalInertia(i->ixx, i->iyy, i->izz, i->ixy, i->ixz, i->iyz));
  return origin * about_com;
}

// urdfdom's parse with its console_bridge messages collected instead of printed: the first error
// becomes the reason in hytrack's own message. console_bridge's handler is process-wide, hence
// the lock.
class ParseMessages final : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && first_error.empty()) first_error = text;
  }
  std::string first_error;
};

urdf::ModelInterfaceSharedPtr ParseUrdf(const std::string& xml, std::string* why) {
  static std::mutex mutex;
  const std::lock_guard<std::mutex> lock(mutex);
  ParseMessages messages;
  console_bridge::useOutputHandler(&messages);
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(xml);
  } catch (...) {
    console_bridge::restorePreviousOutputHandler();
    throw;
  }
  console_bridge::restorePreviousOutputHandler();
  *why = messages.first_error;
  return model;
}

}  // namespace

struct UrdfArm::Kdl {
  KDL::Chain chain;       // base → tip
  KDL::Chain to_contact;  // base → constraint link (a prefix of chain)
  unsigned contact_joints = 0;
  std::string robot;
  // KDL's solvers keep scratch space: one caller at a time.
  mutable std::mutex mutex;
  std::unique_ptr<KDL::ChainDynParam> dynamics;
  std::unique_ptr<KDL::ChainFkSolverPos_recursive> position;
  std::unique_ptr<KDL::ChainJntToJacSolver> jacobian;
  std::unique_ptr<KDL::ChainJntToJacDotSolver> jacobian_dot;
};

bool UrdfArmOptions::IsValid(std::string* error) const {
  const char* k = "UrdfArmOptions";
  if (path.empty()) return Violation(k, "path", "''", "a URDF file", error);
  if (tip_link.empty()) return Violation(k, "tip_link", "''", "the name of the chain's last link", error);
  if (axis < 0 || axis > 2) return Violation(k, "axis", std::to_string(axis), "0 (x), 1 (y) or 2 (z)", error);
  if (!CheckFinite(k, "offset", offset, error)) return false;
  if (!gravity.allFinite()) return Violation(k, "gravity", "non-finite", "finite", error);
  return CheckInHalfOpen(k, "restitution", restitution, 0.0, 1.0, error);
}

UrdfArm::UrdfArm(const UrdfArmOptions& options) : options_(options), kdl_(std::make_unique<Kdl>()) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  const std::string& file = options.path;
  std::ifstream in(file);
  if (!in) throw std::invalid_argument(file + ": cannot be read (missing or not permitted)");
  const std::string xml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::string why;
  const urdf::ModelInterfaceSharedPtr model = ParseUrdf(xml, &why);
  if (!model) {
    throw std::invalid_argument(file + ": not a valid URDF (" + (why.empty() ? "urdfdom could not parse it" : "urdfdom: " + why) + ")");
  }
  kdl_->robot = model->getName();
  auto link = [&](const std::string& name, const char* what) {
    urdf::LinkConstSharedPtr l = model->getLink(name);
    if (!l) {
      std::string known;
      for (const auto& [n, unused] : model->links_) known += (known.empty() ? "" : ", ") + n;
      throw std::invalid_argument(file + ": " + what + " = '" + name + "'. Violated constraint: a link of the URDF (" + known + ").");
    }
    return l;
  };
  const std::string base = options.base_link.empty() ? model->getRoot()->name : options.base_link;
  link(base, "base_link");
  link(options.tip_link, "tip_link");
  const std::string contact = options.constraint_link.empty() ? options.tip_link : options.constraint_link;
  link(contact, "constraint_link");
  // The links from the tip up to the base.
  std::vector<urdf::LinkConstSharedPtr> path;
  for (urdf::LinkConstSharedPtr l = link(options.tip_link, "tip_link"); l->name != base;) {
    path.push_back(l);
    l = l->getParent();
    if (!l) throw std::invalid_argument(file + ": tip_link '" + options.tip_link + "' is not below base_link '" + base + "'");
  }
  bool contact_found = contact == base;
  for (auto it = path.rbegin(); it != path.rend(); ++it) {
    const urdf::Link& l = **it;
    const KDL::Joint joint = ToKdl(*l.parent_joint);
    const KDL::Segment segment(l.name, joint, ToKdl(l.parent_joint->parent_to_joint_origin_transform),
                               ToKdl(l.inertial.get()));
    kdl_->chain.addSegment(segment);
    if (!contact_found) {
      kdl_->to_contact.addSegment(segment);
      contact_found = l.name == contact;
    }
  }
  if (!contact_found) {
    throw std::invalid_argument(file + ": constraint_link = '" + contact + "'. Violated constraint: a link on the chain from '" +
                                base + "' to '" + options.tip_link + "'.");
  }
  if (kdl_->chain.getNrOfJoints() == 0) {
    throw std::invalid_argument(file + ": the chain from '" + base + "' to '" + options.tip_link + "' has no moving joint");
  }
  kdl_->contact_joints = kdl_->to_contact.getNrOfJoints();
  const KDL::Vector g(options.gravity(0), options.gravity(1), options.gravity(2));
  kdl_->dynamics = std::make_unique<KDL::ChainDynParam>(kdl_->chain, g);
  kdl_->position = std::make_unique<KDL::ChainFkSolverPos_recursive>(kdl_->to_contact);
  kdl_->jacobian = std::make_unique<KDL::ChainJntToJacSolver>(kdl_->to_contact);
  kdl_->jacobian_dot = std::make_unique<KDL::ChainJntToJacDotSolver>(kdl_->to_contact);
}

UrdfArm::~UrdfArm() = default;

int UrdfArm::num_dofs() const { return static_cast<int>(kdl_->chain.getNrOfJoints()); }

namespace {
KDL::JntArray Joints(const Eigen::VectorXd& q, unsigned n) {
  KDL::JntArray a(n);
  for (unsigned i = 0; i < n; ++i) a(i) = q(i);
  return a;
}
}  // namespace

void UrdfArm::CalcMassMatrix(const ConstVectorRef& q, Eigen::MatrixXd* M) const {
  const unsigned n = kdl_->chain.getNrOfJoints();
  KDL::JntSpaceInertiaMatrix H(n);
  const std::lock_guard<std::mutex> lock(kdl_->mutex);
  if (kdl_->dynamics->JntToMass(Joints(q, n), H) < 0) throw std::runtime_error("KDL JntToMass failed");
  *M = H.data;
}

void UrdfArm::CalcBiasTerm(double /*t*/, const ConstVectorRef& q, const ConstVectorRef& v, Eigen::VectorXd* h) const {
  const unsigned n = kdl_->chain.getNrOfJoints();
  KDL::JntArray coriolis(n), gravity(n);
  const std::lock_guard<std::mutex> lock(kdl_->mutex);
  if (kdl_->dynamics->JntToCoriolis(Joints(q, n), Joints(v, n), coriolis) < 0 ||
      kdl_->dynamics->JntToGravity(Joints(q, n), gravity) < 0) {
    throw std::runtime_error("KDL JntToCoriolis / JntToGravity failed");
  }
  *h = coriolis.data + gravity.data;
}

double UrdfArm::CalcGap(const ConstVectorRef& q) const {
  KDL::Frame frame;
  const std::lock_guard<std::mutex> lock(kdl_->mutex);
  if (kdl_->position->JntToCart(Joints(q, kdl_->contact_joints), frame) < 0) throw std::runtime_error("KDL JntToCart failed");
  return frame.p(options_.axis) - options_.offset;
}

void UrdfArm::CalcGapJacobian(const ConstVectorRef& q, Eigen::RowVectorXd* W) const {
  const unsigned n = kdl_->chain.getNrOfJoints(), m = kdl_->contact_joints;
  KDL::Jacobian J(m);
  W->setZero(n);  // the joints beyond the constraint link do not move it
  if (m == 0) return;
  const std::lock_guard<std::mutex> lock(kdl_->mutex);
  if (kdl_->jacobian->JntToJac(Joints(q, m), J) < 0) throw std::runtime_error("KDL JntToJac failed");
  for (unsigned j = 0; j < m; ++j) (*W)(j) = J(static_cast<unsigned>(options_.axis), j);
}

double UrdfArm::CalcGapBias(const ConstVectorRef& q, const ConstVectorRef& v) const {
  const unsigned m = kdl_->contact_joints;
  if (m == 0) return 0.0;
  KDL::Twist jdot_qdot;
  const std::lock_guard<std::mutex> lock(kdl_->mutex);
  if (kdl_->jacobian_dot->JntToJacDot(KDL::JntArrayVel(Joints(q, m), Joints(v, m)), jdot_qdot) < 0) {
    throw std::runtime_error("KDL JntToJacDot failed");
  }
  return jdot_qdot.vel(options_.axis);
}

std::string UrdfArm::CoordinateUnit(int i) const {
  int k = 0;
  for (const KDL::Segment& segment : kdl_->chain.segments) {
    const KDL::Joint& j = segment.getJoint();
    if (j.getType() == KDL::Joint::None) continue;
    if (k++ == i) {
      switch (j.getType()) {
        case KDL::Joint::TransAxis:
        case KDL::Joint::TransX:
        case KDL::Joint::TransY:
        case KDL::Joint::TransZ:
          return "m";
        default:
          return "rad";
      }
    }
  }
  return "";
}

const std::string& UrdfArm::robot() const { return kdl_->robot; }

std::vector<std::string> UrdfArm::JointNames() const {
  std::vector<std::string> names;
  for (const KDL::Segment& segment : kdl_->chain.segments) {
    if (segment.getJoint().getType() != KDL::Joint::None) names.push_back(segment.getJoint().getName());
  }
  return names;
}

std::string UrdfArm::Describe() const {
  return "urdf(" + options_.path + ", robot '" + kdl_->robot + "', " + std::to_string(num_dofs()) + " joints, constraint on " +
         "xyz"[options_.axis] + " of '" + (options_.constraint_link.empty() ? options_.tip_link : options_.constraint_link) +
         "' >= " + FormatShortest(options_.offset) + ")";
}

}  // namespace hytrack
