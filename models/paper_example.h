#pragma once

#include <memory>

#include "hytrack/controllers/controller_gains.h"
#include "hytrack/models/paper_feedforward.h"
#include "hytrack/models/paper_reference.h"
#include "hytrack/models/one_dof_plant.h"
#include "hytrack/models/one_dof_reference.h"

namespace hytrack {

/// The illustrative example of Section V: a bouncing ball f = −G with G = 10, ε = 1/2, the
/// feedforward (14) with v = 5, the reference (15) starting at r(0, 0) = (0, v), the plant at
/// x(0, 0) = (2, 10), gains (k_p, k_d) = (0.2, 0.4) and P = [[1.25, 1.25], [1.25, 3.75]].
struct PaperExample {
  BouncingBallParameters ball;
  State x0 = State(2.0, 10.0);  ///< x(0, 0) [m, m/s]
  ControllerGains gains;  ///< defaults are the paper's; restitution follows `ball`
  double t_end = 30.0;

  /// The plant (1): f = −G, restitution ε.
  std::shared_ptr<const OneDofPlant> MakePlant() const;
  /// The feedforward (14).
  std::shared_ptr<const PaperFeedforward> MakeFeedforward() const;
  /// The closed-form reference (15).
  std::shared_ptr<const PaperReference> MakeReference() const;
  /// The reference of (6): the closed form (15) under its feedforward (14) for the plant's force.
  std::shared_ptr<const OneDofReference> MakeTrackedReference() const;
  /// r(0, 0) = (0, v): the reference leaves the constraint at t = 0.
  State ReferenceStart() const { return State(0.0, ball.launch_speed); }
  /// x(0, 0) as the model's q0 and v0 (one entry each).
  Eigen::VectorXd q0() const { return Eigen::VectorXd::Constant(1, x0(0)); }
  Eigen::VectorXd v0() const { return Eigen::VectorXd::Constant(1, x0(1)); }
  /// gains with the law's restitution set to the plant's.
  ControllerGains MatchedGains() const;
};

}  // namespace hytrack
