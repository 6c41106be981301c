#include "hytrack/controllers/controller_gains.h"

#include <cmath>
#include <sstream>

#include <Eigen/Eigenvalues>

#include "hytrack/models/validation.h"

namespace hytrack {
namespace {

std::string MatrixText(const Eigen::Matrix2d& P) {
  std::ostringstream s;
  s.precision(17);
  s << "[[" << P(0, 0) << ", " << P(0, 1) << "], [" << P(1, 0) << ", " << P(1, 1) << "]]";
  return s.str();
}

}  // namespace

bool ControllerGains::IsValid(std::string* error) const {
  const char* kStruct = "ControllerGains";
  if (!CheckPositive(kStruct, "kp", kp, error) || !CheckPositive(kStruct, "kd", kd, error) ||
      !CheckInHalfOpen(kStruct, "restitution", restitution, 0.0, 1.0, error)) {
    return false;
  }
  if (!P.allFinite()) return Violation(kStruct, "P", MatrixText(P), "every entry is finite", error);
  const double scale = P.cwiseAbs().maxCoeff();
  if (std::abs(P(0, 1) - P(1, 0)) > 1e-12 * scale) {
    return Violation(kStruct, "P", MatrixText(P), "P is symmetric", error);
  }
  const Eigen::Matrix2d Ps = 0.5 * (P + P.transpose());
  const double lambda_min = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(Ps).eigenvalues()(0);
  if (!(lambda_min > 0.0)) {
    return Violation(kStruct, "P", MatrixText(P), "P is positive definite (lambda_min > 0)", error);
  }
  return true;
}

}  // namespace hytrack
