// The plant alone (no reference, HybridProblem::reference null) against closed forms: masses
// dropped on a stop bounce at the bouncing ball's times, an arm held by a joint PD with gravity
// compensation follows the linear error dynamics exactly, and the rows carry no reference.

#include <cmath>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "hytrack/controllers/computed_torque_pd.h"
#include "hytrack/models/linear_mechanical_model.h"
#include "hytrack/models/planar_arm.h"
#include "hytrack/solver/simulator.h"
#include "test_doubles.h"

namespace hytrack {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// Two uncoupled unit masses under gravity G = 10, the first above a stop at q1 = 0 (w = e1,
// ε = 1/2), dropped from (5, 3) at rest: mass 1 hits at 1 s with v⁻ = −10 and then every
// 2·10·(1/2)^k/10 s; mass 2 falls freely, q2 = 3 − 5 t².
TEST(PlantAlone, DroppedMassesBounceAtTheClosedFormTimes) {
  LinearMechanicalParameters lp;
  lp.M = MatrixXd::Identity(2, 2);
  lp.force = (VectorXd(2) << -10.0, -10.0).finished();
  lp.w = (VectorXd(2) << 1.0, 0.0).finished();
  lp.restitution = 0.5;
  HybridProblem p;
  p.model = std::make_shared<LinearMechanicalModel>(lp);
  p.q0 = (VectorXd(2) << 5.0, 3.0).finished();
  p.v0 = VectorXd::Zero(2);
  p.t_end = 2.6;
  for (IntegrationMethod m : {IntegrationMethod::kAdams, IntegrationMethod::kAffine}) {
    SCOPED_TRACE(ToString(m));
    const SimulationResult r = Simulator(testing::Tight(m)).Simulate(p);
    ASSERT_TRUE(r.ReachedEnd()) << r.message;
    const std::vector<double> impacts = r.arc.PlantImpactTimes();
    ASSERT_EQ(impacts.size(), 3u);  // 1, 2, 2.5 (the next at 2.75)
    EXPECT_NEAR(impacts[0], 1.0, 1e-9);
    EXPECT_NEAR(impacts[1], 2.0, 1e-9);
    EXPECT_NEAR(impacts[2], 2.5, 1e-9);
    EXPECT_TRUE(r.arc.ReferenceImpactTimes().empty());
    for (const ArcSample& s : r.arc.samples) {
      EXPECT_FALSE(s.has_reference());
      EXPECT_EQ(s.j_r, 0);
      EXPECT_NEAR(s.q(1), 3.0 - 5.0 * s.t * s.t, 1e-8) << s.t;
    }
  }
}

// The arm held at q_d by u = M(q)(−K_p (q − q_d) − K_d v) + h(q, v): ë + 20 ė + 100 e = 0 exactly,
// e(t) = e0 (1 + 10 t) e^{−10 t} from rest, whatever M(q) and h do.
TEST(PlantAlone, ArmHeldByAJointPdFollowsTheLinearErrorDynamics) {
  const auto arm = std::make_shared<PlanarArm>();
  const VectorXd q_d = (VectorXd(2) << 0.8, -1.0).finished();
  HybridProblem p;
  p.model = arm;
  p.law = std::make_shared<testing::PlantLaw>([q_d](const MechanicalModel& m, double t, const VectorXd& q, const VectorXd& v) {
    MatrixXd M;
    VectorXd h;
    m.CalcMassMatrix(q, &M);
    m.CalcBiasTerm(t, q, v, &h);
    return VectorXd(M * (-100.0 * (q - q_d) - 20.0 * v) + h);
  });
  p.q0 = (VectorXd(2) << 0.6, -0.8).finished();
  p.v0 = VectorXd::Zero(2);
  p.t_end = 2.0;
  const SimulationResult r = Simulator(testing::Tight()).Simulate(p);
  ASSERT_TRUE(r.ReachedEnd()) << r.message;
  EXPECT_TRUE(r.arc.PlantImpactTimes().empty());
  const VectorXd e0 = p.q0 - q_d;
  for (const ArcSample& s : r.arc.samples) {
    const VectorXd closed = q_d + e0 * (1.0 + 10.0 * s.t) * std::exp(-10.0 * s.t);
    EXPECT_LT((s.q - closed).cwiseAbs().maxCoeff(), 1e-8) << s.t;
  }
}

// A law that tracks a reference is refused without one, naming the reference.
TEST(PlantAlone, ALawThatNeedsAReferenceIsRefused) {
  HybridProblem p = testing::OneDofProblem(testing::GravityPlant(0.5), testing::PaperLaw("pd"), State(1.0, 0.0), 1.0);
  std::string error;
  EXPECT_FALSE(p.IsValid(&error));
  EXPECT_NE(error.find("reference"), std::string::npos) << error;
  EXPECT_THROW(Simulator().Simulate(p), std::invalid_argument);
}

}  // namespace
}  // namespace hytrack
