// d_ε in n DOF (TrackingErrorMeasure) against what it must satisfy: for n = 1 it
// is (5) (DissipativeDistance), and it is unchanged by a jump of either copy, or of both, at
// random states on the constraint of the `linear` and `planar_arm` models; the pre- and
// post-impact states of one impact are at distance 0. The Euclidean error is not invariant (the
// check can fail).

#include "hytrack/controllers/tracking_error_measure.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>

#include "hytrack/controllers/error_measures.h"
#include "hytrack/models/impact_law.h"
#include "hytrack/models/linear_mechanical_model.h"
#include "hytrack/models/planar_arm.h"

namespace hytrack {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

TEST(TrackingErrorMeasure, ForOneDofIsTheDissipativeDistanceOf5) {
  LinearMechanicalParameters lp;
  lp.M = MatrixXd::Identity(1, 1);
  lp.w = VectorXd::Constant(1, 1.0);
  auto model = std::make_shared<LinearMechanicalModel>(lp);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  for (double eps : {0.3, 0.5, 1.0}) {
    const TrackingErrorMeasure d(model, VectorXd::Zero(1), eps);
    for (int k = 0; k < 1000; ++k) {
      const State r(std::abs(u(rng)), u(rng)), x(std::abs(u(rng)), u(rng));
      const double expected = DissipativeDistance(r, x, eps);
      const double got = d.Distance(VectorXd::Constant(1, r(0)), VectorXd::Constant(1, r(1)),
                                    VectorXd::Constant(1, x(0)), VectorXd::Constant(1, x(1)));
      EXPECT_NEAR(got, expected, 1e-14 * std::max(1.0, expected)) << "eps = " << eps;
    }
  }
}

// A state on the constraint with its normal velocity into it, of a model with its own sampler.
struct OnConstraint {
  VectorXd q, v;
};

class Invariance : public ::testing::TestWithParam<int> {
 protected:
  // 0: a coupled linear model, wᵀq ≥ c; 1: the two-link arm, the tip on the floor.
  std::shared_ptr<const MechanicalModel> Model() const {
    if (GetParam() == 0) {
      LinearMechanicalParameters lp;
      lp.M = (MatrixXd(2, 2) << 1.0, 0.3, 0.3, 0.5).finished();
      lp.K = (MatrixXd(2, 2) << 60.0, -20.0, -20.0, 20.0).finished();
      lp.w = (VectorXd(2) << 1.0, 0.5).finished();
      lp.c = 0.1;
      lp.restitution = 0.6;
      return std::make_shared<LinearMechanicalModel>(lp);
    }
    return std::make_shared<PlanarArm>();
  }
  OnConstraint Sample(const MechanicalModel& m, std::mt19937_64& rng) const {
    std::uniform_real_distribution<double> u(-3.0, 3.0), angle(0.2, 1.3);
    OnConstraint s;
    if (GetParam() == 0) {
      s.q = (VectorXd(2) << u(rng), 0.0).finished();
      s.q(1) = (0.1 - s.q(0)) / 0.5;  // wᵀq = c
    } else {
      const double t1 = angle(rng);
      s.q = (VectorXd(2) << t1, -std::asin(std::sin(t1)) - t1).finished();  // l1 = l2: the tip at height 0
    }
    s.v = (VectorXd(2) << u(rng), u(rng)).finished();
    Eigen::RowVectorXd W;
    m.CalcGapJacobian(s.q, &W);
    if (W.dot(s.v) > 0.0) s.v = -s.v;  // into the constraint: it jumps
    EXPECT_NEAR(m.CalcGap(s.q), 0.0, 1e-12);
    return s;
  }
};

TEST_P(Invariance, UnderAJumpOfEitherCopyOrBoth) {
  const auto model = Model();
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  const double eps = model->restitution();
  const OnConstraint star = Sample(*model, rng);
  const TrackingErrorMeasure d(model, star.q, eps);
  int euclid_changed = 0;
  for (int k = 0; k < 200; ++k) {
    const OnConstraint x = Sample(*model, rng), r = Sample(*model, rng);
    const VectorXd x_post = ApplyImpactLaw(*model, x.q, x.v, eps).v_post;
    const VectorXd r_post = ApplyImpactLaw(*model, r.q, r.v, eps).v_post;
    // Any other state for the copy that does not jump.
    const VectorXd oq = (VectorXd(2) << u(rng), u(rng)).finished(), ov = (VectorXd(2) << u(rng), u(rng)).finished();
    const double before_x = d.Distance(oq, ov, x.q, x.v), after_x = d.Distance(oq, ov, x.q, x_post);
    const double before_r = d.Distance(r.q, r.v, oq, ov), after_r = d.Distance(r.q, r_post, oq, ov);
    const double both_before = d.Distance(r.q, r.v, x.q, x.v), both_after = d.Distance(r.q, r_post, x.q, x_post);
    EXPECT_NEAR(after_x, before_x, 1e-12 * std::max(1.0, before_x)) << k;
    EXPECT_NEAR(after_r, before_r, 1e-12 * std::max(1.0, before_r)) << k;
    EXPECT_NEAR(both_after, both_before, 1e-12 * std::max(1.0, both_before)) << k;
    EXPECT_NEAR(d.Distance(x.q, x.v, x.q, x_post), 0.0, 1e-12) << k;  // the two sides of one impact
    VectorXd e0(4), e1(4);
    e0 << x.q - oq, x.v - ov;
    e1 << x.q - oq, x_post - ov;
    euclid_changed += std::abs(e1.norm() - e0.norm()) > 1e-6;
  }
  EXPECT_GT(euclid_changed, 150);  // |x − r| is not invariant: the check above is not vacuous
}

INSTANTIATE_TEST_SUITE_P(Models, Invariance, ::testing::Values(0, 1),
                         [](const ::testing::TestParamInfo<int>& i) { return i.param == 0 ? "linear" : "planar_arm"; });

TEST(TrackingErrorMeasure, RefusesWhatItCannotBeBuiltOn) {
  auto arm = std::make_shared<PlanarArm>();
  EXPECT_THROW(TrackingErrorMeasure(arm, VectorXd::Zero(2), 0.0), std::invalid_argument);
  EXPECT_THROW(TrackingErrorMeasure(arm, VectorXd::Zero(3), 0.5), std::invalid_argument);
}

}  // namespace
}  // namespace hytrack
