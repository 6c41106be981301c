// The periodic impacting reference generator against its definition: the
// impact conditions, the feedforward that drives the model along it, the exact integrator's
// time basis, and a flight that touches the constraint refused.

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "hytrack/models/impact_law.h"
#include "hytrack/models/linear_mechanical_model.h"
#include "hytrack/models/periodic_impacting_reference.h"
#include "hytrack/models/planar_arm.h"
#include "hytrack/solver/reference_time_basis.h"

namespace hytrack {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

std::shared_ptr<const LinearMechanicalModel> Ball(double restitution) {
  LinearMechanicalParameters p;
  p.M = MatrixXd::Identity(1, 1);
  p.force = (VectorXd(1) << -10.0).finished();  // gravity, G = 10
  p.w = VectorXd::Ones(1);
  p.restitution = restitution;
  return std::make_shared<LinearMechanicalModel>(p);
}

// Integrates M q̈ + h = u_ff over [t0, t1] with RK4 from (q, v): the inverse dynamics checked by
// the forward dynamics.
void Follow(const MechanicalModel& model, const PeriodicImpactingReference& ref, double t0, double t1, VectorXd* q, VectorXd* v) {
  const int steps = 20000;
  const double dt = (t1 - t0) / steps;
  auto f = [&](double t, const VectorXd& qq, const VectorXd& vv, VectorXd* dq, VectorXd* dv) {
    *dq = vv;
    *dv = Acceleration(model, t, qq, vv, ref.Feedforward(t), false);
  };
  for (int k = 0; k < steps; ++k) {
    const double t = t0 + k * dt;
    VectorXd k1q, k1v, k2q, k2v, k3q, k3v, k4q, k4v;
    f(t, *q, *v, &k1q, &k1v);
    f(t + dt / 2, *q + dt / 2 * k1q, *v + dt / 2 * k1v, &k2q, &k2v);
    f(t + dt / 2, *q + dt / 2 * k2q, *v + dt / 2 * k2v, &k3q, &k3v);
    f(t + dt, *q + dt * k3q, *v + dt * k3v, &k4q, &k4v);
    *q += dt / 6 * (k1q + 2 * k2q + 2 * k3q + k4q);
    *v += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
  }
}

TEST(PeriodicReference, MeetsItsImpactConditionsAndItsFeedforwardDrivesTheModelAlongIt) {
  // The elastic ball (ε = 1): v⁺ = −v⁻ = 5, and a flight of T = 2 v / G = 1 s is the free
  // parabola 5 t − 5 t² itself (the quintic through those conditions with q̈ = −G at both ends),
  // which needs no input.
  const auto ball = Ball(1.0);
  PeriodicReferenceOptions o;
  o.q_impact = VectorXd::Zero(1);
  o.v_pre = (VectorXd(1) << -5.0).finished();
  o.period = 1.0;
  const PeriodicImpactingReference ref(ball, o);
  EXPECT_DOUBLE_EQ(ref.v_post()(0), 5.0);
  for (double t : {0.1, 0.3, 0.6, 1.7}) {
    VectorXd q, v;
    ref.Evaluate(t, &q, &v);
    const double tau = t - std::floor(t);
    EXPECT_NEAR(q(0), 5.0 * tau - 5.0 * tau * tau, 1e-12) << t;
    EXPECT_NEAR(ref.Feedforward(t)(0), 0.0, 1e-11) << t;
  }
  // ε = 1/2: v⁺ = 2.5, and the input makes up for what the impact took.
  const PeriodicImpactingReference dissipative(Ball(0.5), o);
  EXPECT_DOUBLE_EQ(dissipative.v_post()(0), 2.5);
  EXPECT_NEAR(dissipative.Feedforward(0.0)(0), 0.0, 1e-12);  // the unforced acceleration at the ends
  // The arm: a generated reference that the model follows under u_ff.
  const auto arm = std::make_shared<PlanarArm>();
  PeriodicReferenceOptions a;
  a.q_impact = (VectorXd(2) << 0.6, -1.2).finished();  // l1 sin θ1 + l2 sin(θ1 + θ2) = 0: the tip on the floor
  a.v_pre = (VectorXd(2) << -2.0, 0.0).finished();       // the shoulder swinging down
  a.period = 0.5;
  const PeriodicImpactingReference arm_ref(arm, a);
  VectorXd q = a.q_impact, v = arm_ref.v_post();
  Follow(*arm, arm_ref, 0.0, a.period, &q, &v);
  EXPECT_LT((q - a.q_impact).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((v - a.v_pre).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_GT(arm_ref.min_gap(), 0.0);
  EXPECT_DOUBLE_EQ(arm_ref.ImpactTime(2), 3 * 0.5);
}

TEST(PeriodicReference, TheTimeBasisGivesTheFlightsAndTheirDerivatives) {
  // The exact integrator's basis z = (1, s, …, s⁵), s = τ/T: (Q, V, A) z is flight k's (q, v, q̈)
  // at every τ, also past its ends, and ż = (0, z_0/T, 2 z_1/T, …) is d z/dt of the powers.
  PeriodicReferenceOptions a;
  a.q_impact = (VectorXd(2) << 0.6, -1.2).finished();
  a.v_pre = (VectorXd(2) << -2.0, 0.0).finished();
  a.period = 0.5;
  a.t0 = 0.3;
  const PeriodicImpactingReference ref(std::make_shared<PlanarArm>(), a);
  const ReferenceTimeBasis basis(ref);
  double z[ReferenceTimeBasis::kSize], dz[ReferenceTimeBasis::kSize], z_plus[ReferenceTimeBasis::kSize];
  for (const long k : {0L, 3L}) {
    for (const double tau : {-0.1, 0.0, 0.17, 0.5, 0.6}) {
      const double t = a.t0 + k * a.period + tau;
      basis.Set(t, k, z);
      VectorXd q, v, acc, q_ref, v_ref, a_ref;
      basis.Evaluate(z, &q, &v, &acc);
      ref.EvaluateOnFlight(t, k, &q_ref, &v_ref, &a_ref);
      EXPECT_LT((q - q_ref).cwiseAbs().maxCoeff(), 1e-12) << "k " << k << " tau " << tau;
      EXPECT_LT((v - v_ref).cwiseAbs().maxCoeff(), 1e-11) << "k " << k << " tau " << tau;
      EXPECT_LT((acc - a_ref).cwiseAbs().maxCoeff(), 1e-10) << "k " << k << " tau " << tau;
      basis.Derivative(z, dz);
      const double h = 1e-6;
      basis.Set(t + h, k, z_plus);
      double z_minus[ReferenceTimeBasis::kSize];
      basis.Set(t - h, k, z_minus);
      for (int i = 0; i < ReferenceTimeBasis::kSize; ++i) {
        EXPECT_NEAR(dz[i], (z_plus[i] - z_minus[i]) / (2.0 * h), 1e-7) << "z_" << i;
      }
    }
  }
}

TEST(PeriodicReference, RefusesAFlightThatTouchesTheConstraint) {
  // The arm's tip leaving the floor slowly and falling back after 0.8 s under gravity: the
  // quintic dips through the floor in between.
  PeriodicReferenceOptions a;
  a.q_impact = (VectorXd(2) << 0.3, -0.6).finished();
  a.v_pre = (VectorXd(2) << -1.0, 0.0).finished();
  a.period = 0.8;
  try {
    PeriodicImpactingReference ref(std::make_shared<PlanarArm>(), a);
    FAIL() << "accepted, min g_N " << ref.min_gap() << " at " << ref.min_gap_time();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("touches the constraint at tau = "), std::string::npos) << e.what();
  }
  PeriodicReferenceOptions o;
  o.q_impact = VectorXd::Zero(1);
  o.period = 0.75;
  o.v_pre = (VectorXd(1) << 1.0).finished();  // moving away from the floor: no impact
  EXPECT_THROW(PeriodicImpactingReference(Ball(0.5), o), std::invalid_argument);
  o.v_pre(0) = -5.0;
  o.q_impact(0) = 0.1;  // off the floor
  EXPECT_THROW(PeriodicImpactingReference(Ball(0.5), o), std::invalid_argument);
}

}  // namespace
}  // namespace hytrack
