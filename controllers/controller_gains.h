#pragma once

#include <string>

#include <Eigen/Core>

namespace hytrack {

/// The parameters every tracking law of the paper takes: the gains of [k_p k_d] in (12), the
/// matrix P of the Lyapunov functions (11), and the restitution coefficient the law assumes.
struct ControllerGains {
  double kp = 0.2;  ///< position gain k_p > 0 [1/s^2]
  double kd = 0.4;  ///< velocity gain k_d > 0 [1/s]
  /// P = Pᵀ ≻ 0 of (11); the default is the paper's P for k_p = 0.2, k_d = 0.4.
  Eigen::Matrix2d P = (Eigen::Matrix2d() << 1.25, 1.25, 1.25, 3.75).finished();
  double restitution = 0.5;  ///< the law's ε ∈ (0, 1]

  /// kp, kd > 0 and finite; P finite, symmetric (to 1e-12 relative) and positive definite;
  /// ε ∈ (0, 1]. The message names the field, its value and the rule.
  bool IsValid(std::string* error) const;
};

}  // namespace hytrack
