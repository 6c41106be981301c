#include "hytrack/models/multi_contact_force.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>

#include "hytrack/models/impact_law.h"
#include "hytrack/models/validation.h"

namespace hytrack {

MultiContactForceOutcome SolveMultiContactForces(const Eigen::MatrixXd& M, const Eigen::MatrixXd& W,
                                                 const Eigen::VectorXd& gaps, const Eigen::VectorXd& normal_velocity,
                                                 const Eigen::VectorXd& bias, const Eigen::VectorXd& force,
                                                 const std::vector<int>& in_contact, double stabilization,
                                                 const LcpOptions& options) {
  const Eigen::Index n = force.size(), m = W.rows();
  if (M.rows() != n || W.cols() != n || gaps.size() != m || normal_velocity.size() != m || bias.size() != m) {
    throw std::invalid_argument("sizes M " + std::to_string(M.rows()) + " x " + std::to_string(M.cols()) + ", W " +
                                std::to_string(W.rows()) + " x " + std::to_string(W.cols()) + ", f " +
                                std::to_string(n) + ", g " + std::to_string(gaps.size()) + ", gamma " +
                                std::to_string(normal_velocity.size()) + ", bias " + std::to_string(bias.size()) +
                                ". Violated constraint: M n x n, W m x n, f n, g, gamma and bias m entries.");
  }
  std::string error;
  if (!CheckMassMatrix(M, "M = " + FormatVector(Eigen::Map<const Eigen::VectorXd>(M.data(), M.size())), &error)) {
    throw std::invalid_argument(error);
  }
  if (!(stabilization >= 0.0) || !std::isfinite(stabilization)) {
    throw std::invalid_argument("stabilization = " + FormatShortest(stabilization) +
                                ". Violated constraint: stabilization >= 0, finite.");
  }
  MultiContactForceOutcome out;
  out.in_contact = in_contact;
  std::sort(out.in_contact.begin(), out.in_contact.end());
  for (std::size_t k = 0; k < out.in_contact.size(); ++k) {
    const int i = out.in_contact[k];
    if (i < 0 || i >= m || (k > 0 && out.in_contact[k - 1] == i)) {
      throw std::invalid_argument("in_contact holds " + std::to_string(i) + ". Violated constraint: distinct indices in [0, " +
                                  std::to_string(m) + ").");
    }
  }
  const Eigen::LLT<Eigen::MatrixXd> llt(M);
  const Eigen::VectorXd free_acceleration = llt.solve(force);
  out.lambda = Eigen::VectorXd::Zero(m);
  const Eigen::Index k = static_cast<Eigen::Index>(out.in_contact.size());
  if (k > 0) {
    Eigen::MatrixXd WA(k, n);
    Eigen::VectorXd b(k);
    const double alpha = stabilization;
    for (Eigen::Index r = 0; r < k; ++r) {
      const Eigen::Index i = out.in_contact[static_cast<std::size_t>(r)];
      WA.row(r) = W.row(i);
      const double target = -2.0 * alpha * normal_velocity(i) - alpha * alpha * gaps(i);
      b(r) = W.row(i).dot(free_acceleration) + bias(i) - target;
    }
    const Eigen::MatrixXd minv_wt = llt.solve(WA.transpose());
    Eigen::MatrixXd D = WA * minv_wt;
    D = 0.5 * (D + D.transpose());
    const LcpSolution lcp = SolveLcp(D, b, options);
    out.rank = lcp.rank;
    if (!lcp.solved) {
      out.message = "the contact LCP has no solution: " + lcp.message;
      out.acceleration = free_acceleration;
      out.normal_acceleration = W * free_acceleration + bias;
      return out;
    }
    for (Eigen::Index r = 0; r < k; ++r) out.lambda(out.in_contact[static_cast<std::size_t>(r)]) = lcp.z(r);
    out.acceleration = free_acceleration + minv_wt * lcp.z;
    const double scale = std::max({1.0, D.cwiseAbs().maxCoeff(), b.cwiseAbs().maxCoeff()});
    for (Eigen::Index r = 0; r < k; ++r) {
      if (lcp.z(r) == 0.0 && lcp.w(r) > options.tolerance * scale) {
        out.lifting.push_back(out.in_contact[static_cast<std::size_t>(r)]);
      }
    }
  } else {
    out.acceleration = free_acceleration;
  }
  out.solved = true;
  out.normal_acceleration = W * out.acceleration + bias;
  return out;
}

}  // namespace hytrack
