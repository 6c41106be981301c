#pragma once

/// @file
/// Stack storage for the laws' intermediate vectors, so that a law evaluated at every
/// right-hand side allocates nothing.

#include <Eigen/Core>

namespace hytrack {

/// The most degrees of freedom a model may have in a run (HybridProblem::IsValid).
inline constexpr int kMaxDofs = 64;

/// A vector of at most kMaxDofs entries, held on the stack.
using LawVector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxDofs, 1>;
/// A stacked (q, v) of at most 2 kMaxDofs entries, held on the stack.
using LawStateVector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, 2 * kMaxDofs, 1>;

}  // namespace hytrack
