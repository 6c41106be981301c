#include "hytrack/controllers/theorem_two_conditions.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>

#include "hytrack/controllers/lmi.h"
#include "hytrack/models/impact_law.h"
#include "hytrack/models/validation.h"

namespace hytrack {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

MatrixXd ErrorDynamics(const MatrixXd& kp, const MatrixXd& kd) {
  const long n = kp.rows();
  MatrixXd A = MatrixXd::Zero(2 * n, 2 * n);
  A.topRightCorner(n, n).setIdentity();
  A.bottomLeftCorner(n, n) = -kp;
  A.bottomRightCorner(n, n) = -kd;
  return A;
}

double MaxEigenvalue(const MatrixXd& symmetric) {
  return Eigen::SelfAdjointEigenSolver<MatrixXd>(0.5 * (symmetric + symmetric.transpose())).eigenvalues().maxCoeff();
}

bool IsScalar(const MatrixXd& m) {
  return (m - m(0, 0) * MatrixXd::Identity(m.rows(), m.cols())).norm() <= 1e-14 * std::max(1.0, m.norm());
}

}  // namespace

// The sampled jumps use the plant's impact law: with another ε in the law they rise whatever
// the gains (that is restitution_matches' condition, not the gains').
bool TheoremTwoReport::GainsHold() const {
  return p_min_eigenvalue > 0.0 && flow_max_eigenvalue < 0.0 && flow_c_max_eigenvalue < 0.0 &&
         jump_max_ratio <= 1.0 + 1e-12 && (!linearization_exact || !restitution_matches || sampled_jump_rise <= 1e-9);
}

bool TheoremTwoReport::Holds() const { return GainsHold() && restitution_matches; }

std::string TheoremTwoReport::FailedCondition() const {
  if (!(p_min_eigenvalue > 0.0)) {
    return "P is not positive definite (min eigenvalue " + FormatShortest(p_min_eigenvalue) + " <= 0)";
  }
  if (!(flow_max_eigenvalue < 0.0)) {
    return "the LMI (13) A'P + PA < 0 is violated (max eigenvalue " + FormatShortest(flow_max_eigenvalue) + " >= 0)";
  }
  if (!(flow_c_max_eigenvalue < 0.0)) {
    return "mode c's flow condition A'Q + QA < 0, Q = G^-T P G^-1, is violated (max eigenvalue " +
           FormatShortest(flow_c_max_eigenvalue) + " >= 0)";
  }
  if (!(jump_max_ratio <= 1.0 + 1e-12)) {
    return "the jump condition lambda_max(P^-1 G'PG) <= 1 is violated (" + FormatShortest(jump_max_ratio) +
           "): V can rise at a second impact";
  }
  if (linearization_exact && restitution_matches && !(sampled_jump_rise <= 1e-9)) {
    return "V rises across sampled jumps by up to " + FormatShortest(sampled_jump_rise) + " of itself";
  }
  return "";
}

std::string TheoremTwoReport::Describe() const {
  std::ostringstream s;
  auto line = [&](const std::string& what, double value, const std::string& rule, bool ok) {
    s << "    " << (ok ? "ok  " : "FAIL") << " " << what << " = " << FormatShortest(value) << " (" << rule << ")\n";
  };
  line("lambda_min(P)", p_min_eigenvalue, "> 0: P positive definite", p_min_eigenvalue > 0.0);
  line("lambda_max(A'P + PA)", flow_max_eigenvalue, "< 0: (13), V_a and V_b decrease in flow", flow_max_eigenvalue < 0.0);
  if (flow_max_eigenvalue < 0.0) s << "    guaranteed decay V' <= -" << FormatShortest(decay_rate) << " V in modes a and b\n";
  line("lambda_max(A'Q + QA), Q = G^-T P G^-1", flow_c_max_eigenvalue, "< 0: V_c decreases in flow", flow_c_max_eigenvalue < 0.0);
  line("lambda_max(P^-1 G'PG)", jump_max_ratio, "<= 1: V does not rise at a second impact (10b, 10c)",
       jump_max_ratio <= 1.0 + 1e-12);
  s << "    " << (restitution_matches ? "ok  " : "FAIL") << " the law's restitution is the plant's (V continuous at first impacts)\n";
  if (!restitution_matches) {
    // With another ε in the law, V jumps at first impacts whatever the gains: the sampled jumps
    // measure that mismatch (the line above), not a condition on P and the gains.
    s << "    n/a  max (V+ - V-)/V- over " << samples << " sampled jumps with the model's impact law = "
      << FormatShortest(sampled_jump_rise) << " (the law's eps is not the plant's: V jumps whatever the gains)\n";
  } else if (linearization_exact) {
    line("max (V+ - V-)/V- over " + std::to_string(samples) + " sampled jumps with the model's impact law", sampled_jump_rise,
         "<= 1e-9: the linearised map is the impact map", sampled_jump_rise <= 1e-9);
  } else {
    s << "    not proven: the impact map is linearised at q*; over " << samples
      << " sampled jumps near q* with the model's impact law V rose by up to " << FormatShortest(sampled_jump_rise)
      << " of itself (V is monitored along runs: summary.json lyapunov)\n";
  }
  return s.str();
}

TheoremTwoReport CheckTheoremTwo(const DissipativeTrackingLaw& law, const MechanicalModel& model, int samples,
                                 unsigned seed) {
  TheoremTwoReport r;
  const MatrixXd& P = law.P();
  const long n = law.kp().rows();
  const MatrixXd A = ErrorDynamics(law.kp(), law.kd());
  r.p_min_eigenvalue = Eigen::SelfAdjointEigenSolver<MatrixXd>(P).eigenvalues().minCoeff();
  r.flow_max_eigenvalue = MaxEigenvalue(A.transpose() * P + P * A);
  if (r.flow_max_eigenvalue < 0.0 && r.p_min_eigenvalue > 0.0) {
    // c = λ_min(P^{-1/2} Q P^{-1/2}) = λ_min(L⁻¹ Q L⁻ᵀ) with P = LLᵀ.
    const Eigen::LLT<MatrixXd> factor(0.5 * (P + P.transpose()));
    const MatrixXd L_inverse = factor.matrixL().solve(MatrixXd::Identity(2 * n, 2 * n));
    const MatrixXd Q = -(A.transpose() * P + P * A);
    r.decay_rate = -MaxEigenvalue(-(L_inverse * Q * L_inverse.transpose()));
  }
  MatrixXd G = MatrixXd::Zero(2 * n, 2 * n), G_inverse = G;
  G.topLeftCorner(n, n) = G.bottomRightCorner(n, n) = law.impact().Pi(law.Restitution());
  G_inverse.topLeftCorner(n, n) = G_inverse.bottomRightCorner(n, n) = law.impact().Pi(1.0 / law.Restitution());
  const MatrixXd Q = G_inverse.transpose() * P * G_inverse;
  r.flow_c_max_eigenvalue = MaxEigenvalue(A.transpose() * Q + Q * A);
  // λ_max(P⁻¹ĜᵀPĜ) = λ_max(L⁻¹ĜᵀPĜL⁻ᵀ) with P = LLᵀ.
  const Eigen::LLT<MatrixXd> llt(0.5 * (P + P.transpose()));
  if (llt.info() == Eigen::Success) {
    const MatrixXd L_inverse = llt.matrixL().solve(MatrixXd::Identity(2 * n, 2 * n));
    r.jump_max_ratio = MaxEigenvalue(L_inverse * G.transpose() * P * G * L_inverse.transpose());
  } else {
    r.jump_max_ratio = std::numeric_limits<double>::infinity();
  }
  // Sampled jumps: first impacts (the tracked error continuous) and second ones (V not rising).
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  auto random = [&](double scale) {
    VectorXd x(n);
    for (long i = 0; i < n; ++i) x(i) = scale * normal(rng);
    return x;
  };
  const double eps = model.restitution();
  auto impact_state = [&](VectorXd* q, VectorXd* v) {
    *q = law.impact().q_star + random(0.05);
    *v = random(1.0);
    ProjectToImpactState(model, q, v);
  };
  auto rise = [&](double before, double after) {
    if (before > 0.0) r.sampled_jump_rise = std::max(r.sampled_jump_rise, (after - before) / before);
  };
  for (int k = 0; k < samples; ++k) {
    VectorXd rq, rv, xq, xv;
    impact_state(&rq, &rv);
    impact_state(&xq, &xv);
    const VectorXd fq = law.impact().q_star + random(0.05).cwiseAbs(), fv = random(1.0);  // a copy in flight
    const VectorXd rv_post = ApplyImpactLaw(model, rq, rv, eps).v_post;
    const VectorXd xv_post = ApplyImpactLaw(model, xq, xv, eps).v_post;
    rise(law.LyapunovFunctions(rq, rv, fq, fv)(0), law.LyapunovFunctions(rq, rv_post, fq, fv)(1));  // r first: a → b
    rise(law.LyapunovFunctions(fq, fv, xq, xv)(0), law.LyapunovFunctions(fq, fv, xq, xv_post)(2));  // x first: a → c
    rise(law.LyapunovFunctions(rq, rv_post, xq, xv)(1), law.LyapunovFunctions(rq, rv_post, xq, xv_post)(0));  // b → a
    rise(law.LyapunovFunctions(rq, rv, xq, xv_post)(2), law.LyapunovFunctions(rq, rv_post, xq, xv_post)(0));  // c → a
  }
  r.samples = samples;
  r.restitution_matches = std::abs(law.Restitution() - eps) <= 1e-12;
  // The impact map (Newton's law) is linear in the state, and equal to its linearisation at q*,
  // when M and W are constant: the forces between impacts do not enter it.
  r.linearization_exact = model.HasConstantMassMatrix() && model.HasLinearConstraint();
  return r;
}

MatrixXd SynthesizeLyapunovMatrix(const MatrixXd& kp, const MatrixXd& kd, const MatrixXd& m_star,
                                  const Eigen::Matrix2d& q2) {
  const long n = kp.rows();
  if (IsScalar(kp) && IsScalar(kd)) {
    const Eigen::Matrix2d p2 = SynthesizeLyapunovMatrix(kp(0, 0), kd(0, 0), q2);
    return DissipativeTrackingLaw::KroneckerP(p2, m_star);
  }
  const MatrixXd A = ErrorDynamics(kp, kd);
  if (Eigen::EigenSolver<MatrixXd>(A).eigenvalues().real().maxCoeff() >= 0.0) {
    throw std::invalid_argument("SynthesizeLyapunovMatrix: A = [[0, I], [-K_p, -K_d]] is not Hurwitz: no P exists");
  }
  if (Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(0.5 * (q2 + q2.transpose())).eigenvalues()(0) <= 0.0) {
    throw std::invalid_argument("SynthesizeLyapunovMatrix: Q is not positive definite");
  }
  // AᵀP + PA = −Q as (I ⊗ Aᵀ + Aᵀ ⊗ I) vec(P) = −vec(Q).
  const long m = 2 * n;
  MatrixXd Q = MatrixXd::Zero(m, m);
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) Q.block(i * n, j * n, n, n) = q2(i, j) * m_star;
  }
  MatrixXd K = MatrixXd::Zero(m * m, m * m);
  const MatrixXd I = MatrixXd::Identity(m, m), At = A.transpose();
  for (long i = 0; i < m; ++i) {
    for (long j = 0; j < m; ++j) {
      K.block(i * m, j * m, m, m) += I(i, j) * At;
      K.block(i * m, j * m, m, m) += At(i, j) * I;
    }
  }
  const VectorXd p = K.partialPivLu().solve(-Eigen::Map<const VectorXd>(Q.data(), m * m));
  const MatrixXd P = Eigen::Map<const MatrixXd>(p.data(), m, m);
  return 0.5 * (P + P.transpose());
}

}  // namespace hytrack
