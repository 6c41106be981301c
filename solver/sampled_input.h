#pragma once

/// @file
/// The sampled-data implementation of a law inside a hybrid run (ImplementationOptions): the
/// sample times, the update waiting for its delay, the noise on the measured state, and the time
/// the applied input spends saturated. The simulator evaluates the law; this class keeps the
/// clock and the hold.

#include <cstdint>
#include <limits>
#include <random>

#include <Eigen/Core>

#include "hytrack/solver/implementation_options.h"

namespace hytrack {

class SampledInput {
 public:
  /// The input's update, computed at a sample and applied at the sample time + delay.
  struct Update {
    Eigen::VectorXd u;       ///< the saturated input, one entry per input
    int mode = 0;            ///< the law's mode at the sample
    bool saturated = false;  ///< u was clamped to ±u_max
  };

  /// Samples at t0 + k·h (h = sample_period; none when 0), updates acting d = delay later,
  /// noise of standard deviations `noise_std` (one per measured component; empty or all zero:
  /// none) from a stream seeded with `seed`.
  SampledInput(double t0, double sample_period, double delay, Eigen::VectorXd noise_std,
               std::uint64_t seed);
  /// The implementation's clock and noise (on (q1…qn, v1…vn)).
  SampledInput(const ImplementationOptions& implementation, double t0);

  /// t_k = t0 + k·h of the next sample not yet taken.
  double NextSampleTime() const;
  /// The earliest of the next sample and the pending update; +inf when continuous.
  double NextStopTime() const;
  /// An update is waiting and its time is t (within `coincidence`).
  bool UpdateDueAt(double t, double coincidence) const;
  /// The next sample is due at t (within `coincidence`).
  bool SampleDueAt(double t, double coincidence) const;

  /// x̃ = x + (σ1 n1, σ2 n2, …) with standard normal n1, n2, … drawn in that order from the
  /// seeded stream, one per component (also where σ_i = 0) when any σ_i > 0; x itself when
  /// noiseless. x has as many components as noise_std.
  template <typename Vector>
  Vector Measure(Vector x) {
    if (!noisy_) return x;
    for (Eigen::Index i = 0; i < x.size(); ++i) x(i) += noise_std_(i) * normal_(rng_);
    return x;
  }
  /// Takes the sample due at t: its update `update` acts at t + d. Advances to the next sample.
  void Schedule(double t, const Update& update);
  /// Applies the pending update at t and returns it; the hold that ends at t is added to the
  /// saturated time if its input was saturated.
  Update Apply(double t);

  /// A continuous law's input since the previous call was saturated (or not) up to t.
  void TrackContinuous(double t, bool saturated);
  /// The time the applied input has been saturated from t0 to t, the hold in progress included.
  double SaturatedTime(double t) const;

 private:
  const double t0_;
  const double sample_period_;
  const double delay_;
  const Eigen::VectorXd noise_std_;
  const bool noisy_;
  long next_sample_ = 0;
  bool pending_ = false;
  Update pending_update_;
  double pending_time_ = 0.0;
  double hold_start_;            // the current hold's start ...
  bool hold_saturated_ = false;  // ... and whether its input is saturated
  double saturated_time_ = 0.0;  // closed holds (sampled) or tracked steps (continuous)
  double last_track_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_;
};

}  // namespace hytrack
