#pragma once

/// @file
/// A configuration on the constraint, g_N(q*) = 0, near a guess: where a generated reference's
/// impacts can happen (reference.q_impact).

#include <string>

#include <Eigen/Core>

#include "hytrack/models/mechanical_model.h"

namespace hytrack {

struct ImpactConfigurationOptions {
  double tolerance = 1e-12;  ///< |g_N(q*)| ≤ tolerance ends the iteration
  int max_iterations = 50;   ///< Newton steps at most

  /// tolerance > 0 and finite, max_iterations ≥ 1.
  bool IsValid(std::string* error) const;
};

struct ImpactConfiguration {
  Eigen::VectorXd q;       ///< q*, the last iterate
  double gap = 0.0;        ///< g_N(q*)
  Eigen::RowVectorXd W;    ///< W(q*) = ∂g_N/∂q: a reference's v_pre needs W v_pre < 0
  int iterations = 0;      ///< Newton steps taken
  bool converged = false;  ///< |g_N(q*)| ≤ tolerance
};

/// Newton's minimum-norm steps on the one equation g_N(q) = 0 from `guess`:
/// q ← q − Wᵀ g_N(q) / (W Wᵀ), halved while they do not reduce |g_N|. Each step is the smallest
/// change of q that zeroes the linearised gap, so q* is, to first order, the point of the
/// constraint nearest to the guess (Euclidean in q). Not converged: W vanished, or the steps
/// stalled (a guess far from any point of the constraint).
/// @throws std::invalid_argument when the options are not valid or the guess has the wrong size
///         or is not finite.
ImpactConfiguration SolveImpactConfiguration(const MechanicalModel& model, const Eigen::VectorXd& guess,
                                             const ImpactConfigurationOptions& options = {});

}  // namespace hytrack
