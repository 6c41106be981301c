#pragma once

/// @file
/// The sampled-data implementation of a law (ImplementationOptions) inside a hybrid run: the
/// sample times, the update waiting for its delay, the noise on the measured state, and the
/// time the applied input spends saturated. HybridSimulator evaluates the law; this class keeps
/// the clock and the hold.

#include <limits>
#include <random>

#include "hytrack/models/force.h"
#include "hytrack/solver/implementation_options.h"

namespace hytrack {

class SampledInput {
 public:
  /// The input's update, computed at a sample and applied at the sample time + delay.
  struct Update {
    double u = 0.0;          ///< the saturated input [m/s^2]
    int mode = 0;            ///< the law's mode at the sample
    bool saturated = false;  ///< u was clamped to ±u_max
  };

  SampledInput(const ImplementationOptions& implementation, double t0);

  /// t_k = t0 + k·h of the next sample not yet taken.
  double NextSampleTime() const;
  /// The earliest of the next sample and the pending update; +inf when continuous.
  double NextStopTime() const;
  /// An update is waiting and its time is t (within `coincidence`).
  bool UpdateDueAt(double t, double coincidence) const;
  /// The next sample is due at t (within `coincidence`).
  bool SampleDueAt(double t, double coincidence) const;

  /// x̃ = x + (σ1 n1, σ2 n2) with standard normal n1, n2 drawn in that order from the seeded
  /// stream (ImplementationOptions::seed); x itself when noiseless.
  State Measure(const State& x);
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
  const ImplementationOptions& implementation_;
  const double t0_;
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
