#include "hytrack/solver/sampled_input.h"

#include <algorithm>
#include <cmath>

namespace hytrack {

SampledInput::SampledInput(const ImplementationOptions& implementation, double t0)
    : implementation_(implementation),
      t0_(t0),
      hold_start_(t0),
      last_track_(t0),
      rng_(implementation.seed) {}

double SampledInput::NextSampleTime() const {
  return t0_ + static_cast<double>(next_sample_) * implementation_.sample_period;
}

double SampledInput::NextStopTime() const {
  double stop = std::numeric_limits<double>::infinity();
  if (implementation_.sampled()) stop = NextSampleTime();
  if (pending_) stop = std::min(stop, pending_time_);
  return stop;
}

bool SampledInput::UpdateDueAt(double t, double coincidence) const {
  return pending_ && std::abs(pending_time_ - t) <= coincidence;
}

bool SampledInput::SampleDueAt(double t, double coincidence) const {
  return implementation_.sampled() && std::abs(NextSampleTime() - t) <= coincidence;
}

State SampledInput::Measure(const State& x) {
  State measured = x;
  if (implementation_.noisy()) {
    measured(0) += implementation_.noise_std(0) * normal_(rng_);
    measured(1) += implementation_.noise_std(1) * normal_(rng_);
  }
  return measured;
}

void SampledInput::Schedule(double t, const Update& update) {
  pending_ = true;
  pending_update_ = update;
  pending_time_ = t + implementation_.delay;
  ++next_sample_;
}

SampledInput::Update SampledInput::Apply(double t) {
  if (hold_saturated_) saturated_time_ += t - hold_start_;
  hold_start_ = t;
  hold_saturated_ = pending_update_.saturated;
  pending_ = false;
  return pending_update_;
}

void SampledInput::TrackContinuous(double t, bool saturated) {
  if (saturated) saturated_time_ += t - last_track_;
  last_track_ = t;
}

double SampledInput::SaturatedTime(double t) const {
  return hold_saturated_ ? saturated_time_ + (t - hold_start_) : saturated_time_;
}

}  // namespace hytrack
