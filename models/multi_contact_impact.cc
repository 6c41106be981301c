#include "hytrack/models/multi_contact_impact.h"

#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>

#include "hytrack/models/impact_law.h"
#include "hytrack/models/validation.h"

namespace hytrack {

bool MultiContactImpactOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& field, double value, const std::string& rule) {
    if (error != nullptr) {
      *error = "MultiContactImpactOptions::" + field + " = " + FormatShortest(value) + ". Violated constraint: " + rule + ".";
    }
    return false;
  };
  if (!(gap_tolerance >= 0.0) || !std::isfinite(gap_tolerance)) {
    return fail("gap_tolerance", gap_tolerance, "gap_tolerance >= 0, finite");
  }
  if (!(velocity_tolerance >= 0.0) || !std::isfinite(velocity_tolerance)) {
    return fail("velocity_tolerance", velocity_tolerance, "velocity_tolerance >= 0, finite");
  }
  return lcp.IsValid(error);
}

MultiContactImpactOutcome ApplyMultiContactImpact(const Eigen::MatrixXd& M, const Eigen::MatrixXd& W,
                                                  const Eigen::VectorXd& gaps, const Eigen::VectorXd& v_pre,
                                                  const Eigen::VectorXd& restitution,
                                                  const MultiContactImpactOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  const Eigen::Index n = v_pre.size(), m = W.rows();
  if (M.rows() != n || W.cols() != n || gaps.size() != m || restitution.size() != m) {
    throw std::invalid_argument("sizes M " + std::to_string(M.rows()) + " x " + std::to_string(M.cols()) + ", W " +
                                std::to_string(W.rows()) + " x " + std::to_string(W.cols()) + ", v " +
                                std::to_string(n) + ", g " + std::to_string(gaps.size()) + ", restitution " +
                                std::to_string(restitution.size()) +
                                ". Violated constraint: M n x n, W m x n, v n, g and restitution m entries.");
  }
  if (!CheckMassMatrix(M, "M = " + FormatVector(Eigen::Map<const Eigen::VectorXd>(M.data(), M.size())), &error)) {
    throw std::invalid_argument(error);
  }
  for (Eigen::Index i = 0; i < m; ++i) {
    if (!(restitution(i) >= 0.0 && restitution(i) <= 1.0)) {
      throw std::invalid_argument("restitution[" + std::to_string(i) + "] = " + FormatShortest(restitution(i)) +
                                  ". Violated constraint: 0 <= restitution <= 1.");
    }
  }
  MultiContactImpactOutcome out;
  out.normal_velocity_pre = W * v_pre;
  out.impulse = Eigen::VectorXd::Zero(m);
  out.v_post = v_pre;
  for (Eigen::Index i = 0; i < m; ++i) {
    if (gaps(i) <= options.gap_tolerance && out.normal_velocity_pre(i) <= options.velocity_tolerance) {
      out.involved.push_back(static_cast<int>(i));
    }
  }
  const Eigen::Index k = static_cast<Eigen::Index>(out.involved.size());
  const Eigen::LLT<Eigen::MatrixXd> llt(M);
  if (k > 0) {
    Eigen::MatrixXd WI(k, n);
    Eigen::VectorXd b(k);
    for (Eigen::Index r = 0; r < k; ++r) {
      const Eigen::Index i = out.involved[static_cast<std::size_t>(r)];
      WI.row(r) = W.row(i);
      const double gamma = out.normal_velocity_pre(i);
      const double e = gamma < -options.velocity_tolerance ? restitution(i) : 0.0;  // at rest: no rebound
      b(r) = (1.0 + e) * gamma;
    }
    const Eigen::MatrixXd minv_wt = llt.solve(WI.transpose());  // M⁻¹ W_Iᵀ (n × k)
    Eigen::MatrixXd D = WI * minv_wt;
    D = 0.5 * (D + D.transpose());  // symmetric to rounding
    const LcpSolution lcp = SolveLcp(D, b, options.lcp);
    out.rank = lcp.rank;
    out.lcp_residual = lcp.residual;
    if (!lcp.solved) {
      out.message = "the impact LCP of constraints " + FormatVector(Eigen::Map<const Eigen::VectorXi>(out.involved.data(), k).cast<double>()) +
                    " has no solution: " + lcp.message;
      out.normal_velocity_post = out.normal_velocity_pre;
      return out;
    }
    for (Eigen::Index r = 0; r < k; ++r) out.impulse(out.involved[static_cast<std::size_t>(r)]) = lcp.z(r);
    out.v_post = v_pre + minv_wt * lcp.z;
  }
  out.solved = true;
  out.normal_velocity_post = W * out.v_post;
  out.energy_loss = -0.5 * out.impulse.dot(out.normal_velocity_post + out.normal_velocity_pre);
  return out;
}

}  // namespace hytrack
