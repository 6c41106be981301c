// SampledInput: the clock and the hold of a sampled law (ImplementationOptions), against the
// definitions t_k = t0 + k·h, u_k acting on [t_k + d, t_{k+1} + d), and the saturated time as
// the length of the holds whose input was clamped.

#include "hytrack/solver/sampled_input.h"

#include "hytrack/models/force.h"  // State

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace hytrack {
namespace {

constexpr double kTol = 1e-15;

ImplementationOptions Sampled(double h, double d) {
  ImplementationOptions o;
  o.sample_period = h;
  o.delay = d;
  return o;
}

TEST(SampledInput, ContinuousHasNoStopTimes) {
  const ImplementationOptions o;
  SampledInput input(o, 2.0);
  EXPECT_EQ(input.NextStopTime(), std::numeric_limits<double>::infinity());
  EXPECT_FALSE(input.SampleDueAt(2.0, kTol));
  EXPECT_FALSE(input.UpdateDueAt(2.0, kTol));
  const State x(1.5, -2.0);
  EXPECT_EQ(input.Measure(x), x);  // no noise: the exact state
}

TEST(SampledInput, SamplesAtMultiplesOfThePeriodAndUpdatesAfterTheDelay) {
  const ImplementationOptions o = Sampled(0.1, 0.03);
  SampledInput input(o, 1.0);
  for (int k = 0; k < 5; ++k) {
    const double tk = 1.0 + k * 0.1;
    EXPECT_DOUBLE_EQ(input.NextSampleTime(), tk);
    EXPECT_TRUE(input.SampleDueAt(tk, kTol));
    EXPECT_DOUBLE_EQ(input.NextStopTime(), tk);  // nothing pending before the sample
    SampledInput::Update u;
    u.u = Eigen::VectorXd::Constant(1, k);
    u.mode = k % 2;
    input.Schedule(tk, u);
    // The update waits for its delay, before the next sample.
    EXPECT_DOUBLE_EQ(input.NextStopTime(), tk + 0.03);
    EXPECT_FALSE(input.UpdateDueAt(tk, kTol));
    EXPECT_TRUE(input.UpdateDueAt(tk + 0.03, 1e-12));
    const SampledInput::Update applied = input.Apply(tk + 0.03);
    EXPECT_EQ(applied.u(0), k);
    EXPECT_EQ(applied.mode, k % 2);
    EXPECT_FALSE(input.UpdateDueAt(tk + 0.03, 1e-12));
  }
}

// With d = h the update of t_k is due at t_{k+1}, together with that sample.
TEST(SampledInput, DelayOfOnePeriodLandsOnTheNextSample) {
  const ImplementationOptions o = Sampled(0.25, 0.25);
  SampledInput input(o, 0.0);
  input.Schedule(0.0, SampledInput::Update{});
  EXPECT_DOUBLE_EQ(input.NextStopTime(), 0.25);
  EXPECT_TRUE(input.UpdateDueAt(0.25, kTol));
  EXPECT_TRUE(input.SampleDueAt(0.25, kTol));
}

// Holds of saturated inputs add their length: saturated on [0.2, 0.5) and [0.7, now).
TEST(SampledInput, SaturatedTimeIsTheLengthOfTheSaturatedHolds) {
  const ImplementationOptions o = Sampled(0.1, 0.0);
  SampledInput input(o, 0.0);
  auto update_at = [&](double t, bool saturated) {
    SampledInput::Update u;
    u.saturated = saturated;
    input.Schedule(t, u);
    input.Apply(t);
  };
  update_at(0.0, false);
  update_at(0.2, true);
  EXPECT_NEAR(input.SaturatedTime(0.35), 0.15, kTol);  // the hold in progress counts
  update_at(0.5, false);
  EXPECT_NEAR(input.SaturatedTime(0.6), 0.3, kTol);
  update_at(0.7, true);
  EXPECT_NEAR(input.SaturatedTime(1.0), 0.6, 1e-15 * 4);
}

TEST(SampledInput, ContinuousSaturatedTimeSumsTheSaturatedSteps) {
  const ImplementationOptions o;
  SampledInput input(o, 0.0);
  input.TrackContinuous(0.1, false);
  input.TrackContinuous(0.4, true);   // (0.1, 0.4] saturated
  input.TrackContinuous(0.45, false);
  input.TrackContinuous(0.5, true);   // (0.45, 0.5] saturated
  EXPECT_NEAR(input.SaturatedTime(0.5), 0.35, kTol * 4);
}

// x̃ = x + σ n with n standard normal: over many samples the mean error is 0 and its standard
// deviation σ (to 3 standard errors), the two components independent; the same seed gives the
// same stream, another seed another.
TEST(SampledInput, NoiseIsGaussianWithTheGivenDeviationsAndSeeded) {
  ImplementationOptions o = Sampled(0.01, 0.0);
  o.noise_std = State(0.2, 0.05);
  o.seed = 7;
  SampledInput input(o, 0.0), same(o, 0.0);
  ImplementationOptions other_seed = o;
  other_seed.seed = 8;
  SampledInput other(other_seed, 0.0);
  const State x(1.0, -3.0);
  const int n = 40000;
  double mean[2] = {0, 0}, square[2] = {0, 0}, cross = 0.0;
  bool all_same = true, any_other = false;
  for (int i = 0; i < n; ++i) {
    const State e = input.Measure(x) - x;
    all_same = all_same && (same.Measure(x) - x) == e;
    any_other = any_other || (other.Measure(x) - x) != e;
    for (int c = 0; c < 2; ++c) {
      mean[c] += e(c) / n;
      square[c] += e(c) * e(c) / n;
    }
    cross += e(0) * e(1) / n;
  }
  EXPECT_TRUE(all_same);
  EXPECT_TRUE(any_other);
  for (int c = 0; c < 2; ++c) {
    const double sigma = o.noise_std(c);
    EXPECT_NEAR(mean[c], 0.0, 3.0 * sigma / std::sqrt(n)) << c;
    // The sample variance's standard error is σ²·sqrt(2/n).
    EXPECT_NEAR(square[c], sigma * sigma, 3.0 * sigma * sigma * std::sqrt(2.0 / n)) << c;
  }
  EXPECT_NEAR(cross, 0.0, 3.0 * 0.2 * 0.05 / std::sqrt(n));
}

}  // namespace
}  // namespace hytrack
