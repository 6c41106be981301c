#include "hytrack/models/lcp.h"

#include <algorithm>
#include <bitset>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>

#include "hytrack/models/validation.h"

namespace hytrack {
namespace {

// The index sets of m unknowns, smallest first: the empty set (nothing pushes) is tried before
// any impulse, and among sets of one size the lower indices first.
std::vector<unsigned long> IndexSetsBySize(int m) {
  std::vector<unsigned long> sets(1ul << m);
  std::iota(sets.begin(), sets.end(), 0ul);
  std::stable_sort(sets.begin(), sets.end(), [](unsigned long a, unsigned long b) {
    return std::bitset<64>(a).count() < std::bitset<64>(b).count();
  });
  return sets;
}

}  // namespace

bool LcpOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& field, double value, const std::string& rule) {
    if (error != nullptr) {
      *error = "LcpOptions::" + field + " = " + FormatShortest(value) + ". Violated constraint: " + rule + ".";
    }
    return false;
  };
  if (!(tolerance > 0.0) || !std::isfinite(tolerance)) return fail("tolerance", tolerance, "tolerance > 0, finite");
  if (max_size < 1 || max_size > 20) return fail("max_size", max_size, "1 <= max_size <= 20");
  return true;
}

LcpSolution SolveLcp(const Eigen::MatrixXd& D, const Eigen::VectorXd& b, const LcpOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  LcpSolution out;
  const Eigen::Index m = b.size();
  if (D.rows() != m || D.cols() != m) {
    out.message = "D is " + std::to_string(D.rows()) + " x " + std::to_string(D.cols()) + " but b has " +
                  std::to_string(m) + " entries. Violated constraint: D is m x m for b of m entries.";
    return out;
  }
  if (m > options.max_size) {
    out.message = "the LCP has " + std::to_string(m) + " unknowns. Violated constraint: at most LcpOptions::max_size = " +
                  std::to_string(options.max_size) + " (enumeration tries 2^m index sets).";
    return out;
  }
  if (!D.allFinite() || !b.allFinite()) {
    out.message = "D or b is not finite. Violated constraint: finite entries.";
    return out;
  }
  const double scale = std::max({1.0, m > 0 ? D.cwiseAbs().maxCoeff() : 0.0, m > 0 ? b.cwiseAbs().maxCoeff() : 0.0});
  const double tol = options.tolerance * scale;
  if (m > 0) {
    if ((D - D.transpose()).cwiseAbs().maxCoeff() > tol) {
      out.message = "D is not symmetric. Violated constraint: D = W M^-1 W^T is symmetric.";
      return out;
    }
    const double lowest = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(D, Eigen::EigenvaluesOnly).eigenvalues()(0);
    if (lowest < -tol) {
      out.message = "D has the eigenvalue " + FormatShortest(lowest) +
                    ". Violated constraint: D = W M^-1 W^T is positive semidefinite.";
      return out;
    }
    Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> full(D);
    full.setThreshold(options.tolerance);
    out.rank = static_cast<int>(full.rank());
  }
  for (const unsigned long set : IndexSetsBySize(static_cast<int>(m))) {
    std::vector<Eigen::Index> in;
    for (Eigen::Index i = 0; i < m; ++i) {
      if (set & (1ul << i)) in.push_back(i);
    }
    Eigen::VectorXd z = Eigen::VectorXd::Zero(m);
    if (!in.empty()) {
      const Eigen::Index k = static_cast<Eigen::Index>(in.size());
      Eigen::MatrixXd Dss(k, k);
      Eigen::VectorXd bs(k);
      for (Eigen::Index r = 0; r < k; ++r) {
        bs(r) = b(in[static_cast<std::size_t>(r)]);
        for (Eigen::Index c = 0; c < k; ++c) Dss(r, c) = D(in[static_cast<std::size_t>(r)], in[static_cast<std::size_t>(c)]);
      }
      Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(Dss);
      cod.setThreshold(options.tolerance);
      const Eigen::VectorXd zs = cod.solve(-bs);
      if (!zs.allFinite()) continue;
      for (Eigen::Index r = 0; r < k; ++r) z(in[static_cast<std::size_t>(r)]) = zs(r);
    }
    const Eigen::VectorXd w = D * z + b;
    double residual = 0.0;
    for (Eigen::Index i = 0; i < m; ++i) {
      residual = std::max({residual, -z(i), -w(i), std::abs(z(i) * w(i)) / scale});
    }
    if (residual <= tol) {
      out.solved = true;
      out.z = z.cwiseMax(0.0);  // −tol ≤ z_i < 0 is rounding of a zero impulse
      out.w = D * out.z + b;
      out.active = set;
      out.residual = residual;
      return out;
    }
  }
  out.message = "no index set solves the LCP. Violated constraint: a feasible LCP (w = D z + b >= 0 for some z >= 0).";
  return out;
}

}  // namespace hytrack
