#include "hytrack/controllers/lmi.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include <Eigen/Dense>

namespace hytrack {

Eigen::Matrix2d ErrorDynamicsMatrix(double kp, double kd) {
  Eigen::Matrix2d A;
  A << 0.0, 1.0, -kp, -kd;
  return A;
}

LmiReport CheckTheoremTwo(const Eigen::Matrix2d& P, double kp, double kd) {
  LmiReport report;
  const double scale = std::max(P.cwiseAbs().maxCoeff(), 1e-300);
  report.p_symmetric = P.allFinite() && std::abs(P(0, 1) - P(1, 0)) <= 1e-12 * scale;
  const Eigen::Matrix2d Ps = 0.5 * (P + P.transpose());
  const Eigen::Vector2d p_eig = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(Ps).eigenvalues();
  report.p_min_eigenvalue = p_eig(0);
  report.p_max_eigenvalue = p_eig(1);
  report.p_positive_definite = p_eig(0) > 0.0;
  const Eigen::Matrix2d A = ErrorDynamicsMatrix(kp, kd);
  const Eigen::Matrix2d M = Ps * A + A.transpose() * Ps;  // left side of (13)
  report.lmi_max_eigenvalue = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(M).eigenvalues()(1);
  if (report.Holds()) {
    // Generalised eigenvalues of (Q, P): the best c with eᵀQe ≥ c eᵀPe.
    const Eigen::Matrix2d Q = -M;
    Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::Matrix2d> ges(Q, Ps);
    report.decay_rate = ges.eigenvalues()(0);
  }
  return report;
}

std::string LmiReport::FailedCondition() const {
  std::ostringstream s;
  if (!p_symmetric) {
    s << "P is not symmetric";
  } else if (!p_positive_definite) {
    s << "P is not positive definite (min eigenvalue " << p_min_eigenvalue << ")";
  } else if (!(lmi_max_eigenvalue < 0.0)) {
    s << "the LMI (13) PA + AᵀP ≺ 0 is violated (max eigenvalue " << lmi_max_eigenvalue << " >= 0)";
  }
  return s.str();
}

std::string LmiReport::Describe() const {
  std::ostringstream s;
  s << "P symmetric:                 " << (p_symmetric ? "yes" : "NO") << "\n"
    << "P positive definite:         " << (p_positive_definite ? "yes" : "NO")
    << " (eigenvalues " << p_min_eigenvalue << ", " << p_max_eigenvalue << ")\n"
    << "LMI (13) PA + A'P < 0:       " << (lmi_max_eigenvalue < 0.0 ? "yes" : "NO")
    << " (largest eigenvalue " << lmi_max_eigenvalue << ")\n"
    << "decay rate bound c in (10d): " << decay_rate;
  return s.str();
}

Eigen::Matrix2d SynthesizeLyapunovMatrix(double kp, double kd, const Eigen::Matrix2d& Q) {
  if (!(kp > 0.0) || !(kd > 0.0) || !std::isfinite(kp) || !std::isfinite(kd)) {
    std::ostringstream s;
    s << "SynthesizeLyapunovMatrix: kp = " << kp << ", kd = " << kd
      << ". Violated constraint: kp > 0 and kd > 0 (A must be Hurwitz).";
    throw std::invalid_argument(s.str());
  }
  const Eigen::Matrix2d Qs = 0.5 * (Q + Q.transpose());
  if (!Q.allFinite() || std::abs(Q(0, 1) - Q(1, 0)) > 1e-12 * Q.cwiseAbs().maxCoeff() ||
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(Qs).eigenvalues()(0) <= 0.0) {
    throw std::invalid_argument(
        "SynthesizeLyapunovMatrix: Q. Violated constraint: Q is symmetric positive definite.");
  }
  // vec(AᵀP + PA) = (I ⊗ Aᵀ + Aᵀ ⊗ I) vec(P) for column-major vec.
  const Eigen::Matrix2d A = ErrorDynamicsMatrix(kp, kd);
  const Eigen::Matrix2d At = A.transpose();
  const Eigen::Matrix2d I = Eigen::Matrix2d::Identity();
  Eigen::Matrix4d K;
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) {
      K.block<2, 2>(2 * i, 2 * j) = I(i, j) * At + At(i, j) * I;
    }
  }
  Eigen::Vector4d rhs;
  rhs << -Qs(0, 0), -Qs(1, 0), -Qs(0, 1), -Qs(1, 1);
  const Eigen::Vector4d p = K.fullPivLu().solve(rhs);
  Eigen::Matrix2d P;
  P << p(0), p(2), p(1), p(3);
  return 0.5 * (P + P.transpose());
}

}  // namespace hytrack
