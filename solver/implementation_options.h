#pragma once

/// @file
/// How a law is implemented on a rig: sampled with a zero-order hold, with a delay, saturated,
/// and reading a noisy state. The default is the paper's idealisation: continuous, exact state,
/// unbounded input.

#include <cstdint>
#include <limits>
#include <string>

#include "hytrack/models/force.h"

namespace hytrack {

struct ImplementationOptions {
  /// h [s]: the law runs at t_k = t0 + k·h and its input is held (zero-order hold) until the
  /// next update; 0 means continuous, as in the paper. ≥ 0.
  double sample_period = 0.0;
  /// d [s]: u_k computed at t_k is applied on [t_k + d, t_{k+1} + d); u = 0 before the first
  /// update takes effect. In [0, h]; 0 when continuous.
  double delay = 0.0;
  /// |u| ≤ u_max, applied after the law (the contact force and lift-off see the saturated u);
  /// +infinity means no bound. > 0.
  double u_max = std::numeric_limits<double>::infinity();
  /// Standard deviations [m, m/s] of independent Gaussian noise on the sampled x1 and x2; only
  /// with h > 0. ≥ 0.
  State noise_std = State::Zero();
  /// The seed of the noise (sweeps derive one stream per point from it).
  std::uint64_t seed = 0;

  bool sampled() const { return sample_period > 0.0; }
  bool saturated() const { return u_max < std::numeric_limits<double>::infinity(); }
  bool noisy() const { return noise_std(0) > 0.0 || noise_std(1) > 0.0; }
  /// The continuous, exact, unbounded law of the paper.
  bool ideal() const { return !sampled() && !saturated() && !noisy(); }

  /// False with "ImplementationOptions::field = value. Violated constraint: rule." on failure.
  bool IsValid(std::string* error) const;
};

/// The seed of sweep point `index` from the scenario's seed (splitmix64 of both), so that every
/// point has its own stream whatever the threads or MPI ranks that run it.
std::uint64_t PointSeed(std::uint64_t seed, std::uint64_t index);

}  // namespace hytrack
