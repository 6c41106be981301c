#include "hytrack/solver/sampled_input.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace hytrack {

SampledInput::SampledInput(double t0, double sample_period, double delay,
                           Eigen::VectorXd noise_std, std::uint64_t seed)
    : t0_(t0),
      sample_period_(sample_period),
      delay_(delay),
      noise_std_(std::move(noise_std)),
      noisy_(noise_std_.size() > 0 && (noise_std_.array() > 0.0).any()),
      hold_start_(t0),
      last_track_(t0),
      rng_(seed) {}

SampledInput::SampledInput(const ImplementationOptions& implementation, double t0)
    : SampledInput(t0, implementation.sample_period, implementation.delay, implementation.noise_std,
                   implementation.seed) {}

double SampledInput::NextSampleTime() const {
  return t0_ + static_cast<double>(next_sample_) * sample_period_;
}

double SampledInput::NextStopTime() const {
  double stop = std::numeric_limits<double>::infinity();
  if (sample_period_ > 0.0) stop = NextSampleTime();
  if (pending_) stop = std::min(stop, pending_time_);
  return stop;
}

bool SampledInput::UpdateDueAt(double t, double coincidence) const {
  return pending_ && std::abs(pending_time_ - t) <= coincidence;
}

bool SampledInput::SampleDueAt(double t, double coincidence) const {
  return sample_period_ > 0.0 && std::abs(NextSampleTime() - t) <= coincidence;
}

void SampledInput::Schedule(double t, const Update& update) {
  pending_ = true;
  pending_update_ = update;
  pending_time_ = t + delay_;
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
