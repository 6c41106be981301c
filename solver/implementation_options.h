#pragma once

/// @file
/// How a law is implemented on a rig: sampled with a zero-order hold, with a delay, saturated
/// per input, and reading a noisy state. The default is the paper's idealisation: continuous,
/// exact state, unbounded input.

#include <cstdint>
#include <string>

#include <Eigen/Core>

namespace hytrack {

struct ImplementationOptions {
  /// h [s]: the law runs at t_k = t0 + k·h and its input is held (zero-order hold) until the
  /// next update; 0 means continuous, as in the paper. ≥ 0.
  double sample_period = 0.0;
  /// d [s]: u_k computed at t_k is applied on [t_k + d, t_{k+1} + d); u = 0 before the first
  /// update takes effect. In [0, h]; 0 when continuous.
  double delay = 0.0;
  /// |u_i| ≤ u_max_i for each input, after the law (the contact force and lift-off see the
  /// saturated u); empty: unbounded. One entry per input, each > 0 (+inf: that input unbounded).
  Eigen::VectorXd u_max;
  /// Standard deviations of independent Gaussian noise on the sampled (q1…qn, v1…vn) [in q's and
  /// v's units]: 2n entries ≥ 0, only with h > 0; empty: none.
  Eigen::VectorXd noise_std;
  /// The seed of the noise (sweeps derive one stream per point from it).
  std::uint64_t seed = 0;

  bool sampled() const { return sample_period > 0.0; }
  bool saturated() const { return u_max.size() > 0; }
  bool noisy() const { return noise_std.size() > 0 && (noise_std.array() > 0.0).any(); }
  /// The continuous, exact, unbounded law of the paper.
  bool ideal() const { return !sampled() && !saturated() && !noisy(); }

  /// False with "ImplementationOptions::field = value. Violated constraint: rule." for a model
  /// of n DOF and `num_inputs` inputs.
  bool IsValid(int n, int num_inputs, std::string* error) const;
};

/// The seed of sweep point `index` from the scenario's seed (splitmix64 of both), so that every
/// point has its own stream whatever the threads or MPI ranks that run it.
std::uint64_t PointSeed(std::uint64_t seed, std::uint64_t index);

}  // namespace hytrack
