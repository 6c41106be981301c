#include "hytrack/controllers/controller_gains.h"

#include <cmath>

#include <Eigen/Eigenvalues>

#include "hytrack/models/validation.h"

namespace hytrack {

std::string FormatMatrix(const Eigen::MatrixXd& m) {
  if (m.rows() == 1 && m.cols() == 1) return FormatShortest(m(0, 0));
  std::string s = "[";
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    s += i ? ", [" : "[";
    for (Eigen::Index j = 0; j < m.cols(); ++j) s += (j ? ", " : "") + FormatShortest(m(i, j));
    s += "]";
  }
  return s + "]";
}

Eigen::MatrixXd ControllerGains::PaperP() {
  Eigen::MatrixXd P(2, 2);
  P << 1.25, 1.25, 1.25, 3.75;
  return P;
}

ControllerGains ControllerGains::OneDof(double kp, double kd, const Eigen::Matrix2d& P, double restitution) {
  ControllerGains g;
  g.kp(0, 0) = kp;
  g.kd(0, 0) = kd;
  g.P = P;
  g.restitution = restitution;
  return g;
}

ControllerGains ControllerGains::Diagonal(int n, double kp, double kd, const Eigen::MatrixXd& P, double restitution) {
  ControllerGains g;
  g.kp = kp * Eigen::MatrixXd::Identity(n, n);
  g.kd = kd * Eigen::MatrixXd::Identity(n, n);
  g.P = P;
  g.restitution = restitution;
  return g;
}

bool ControllerGains::IsValid(std::string* error) const {
  const char* kStruct = "ControllerGains";
  const Eigen::Index n = kp.rows();
  auto size = [](const Eigen::MatrixXd& m) { return std::to_string(m.rows()) + " x " + std::to_string(m.cols()); };
  if (n == 0 || kp.cols() != n) return Violation(kStruct, "kp", size(kp), "a square matrix, n >= 1", error);
  if (kd.rows() != n || kd.cols() != n) {
    return Violation(kStruct, "kd", size(kd), "n x n like kp (n = " + std::to_string(n) + ")", error);
  }
  if (!kp.allFinite()) return Violation(kStruct, "kp", FormatMatrix(kp), "every entry is finite", error);
  if (!kd.allFinite()) return Violation(kStruct, "kd", FormatMatrix(kd), "every entry is finite", error);
  if (n == 1) {
    if (!CheckPositive(kStruct, "kp", kp(0, 0), error) || !CheckPositive(kStruct, "kd", kd(0, 0), error)) return false;
  } else {
    // ë + K_d ė + K_p e = 0 decays: A = [[0, I], [−K_p, −K_d]] is Hurwitz.
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * n, 2 * n);
    A.topRightCorner(n, n).setIdentity();
    A.bottomLeftCorner(n, n) = -kp;
    A.bottomRightCorner(n, n) = -kd;
    const double growth = Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues().real().maxCoeff();
    if (!(growth < 0.0)) {
      return Violation(kStruct, "kp, kd", FormatMatrix(kp) + ", " + FormatMatrix(kd),
                       "the error dynamics e'' + kd e' + kp e = 0 decay (largest real part of an eigenvalue " +
                           FormatShortest(growth) + " < 0)",
                       error);
    }
  }
  if (!CheckInHalfOpen(kStruct, "restitution", restitution, 0.0, 1.0, error)) return false;
  if (P.rows() != 2 * n || P.cols() != 2 * n) {
    return Violation(kStruct, "P", size(P), "2n x 2n = " + std::to_string(2 * n) + " x " + std::to_string(2 * n), error);
  }
  if (!P.allFinite()) return Violation(kStruct, "P", FormatMatrix(P), "every entry is finite", error);
  const double scale = P.cwiseAbs().maxCoeff();
  if ((P - P.transpose()).cwiseAbs().maxCoeff() > 1e-12 * scale) {
    return Violation(kStruct, "P", FormatMatrix(P), "P is symmetric", error);
  }
  const Eigen::MatrixXd Ps = 0.5 * (P + P.transpose());
  const double lambda_min = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(Ps).eigenvalues()(0);
  if (!(lambda_min > 0.0)) {
    return Violation(kStruct, "P", FormatMatrix(P), "P is positive definite (lambda_min > 0)", error);
  }
  return true;
}

}  // namespace hytrack
