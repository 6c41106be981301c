#include "hytrack/solver/implementation_options.h"

#include <cmath>

#include "hytrack/models/validation.h"

namespace hytrack {

bool ImplementationOptions::IsValid(int n, int num_inputs, std::string* error) const {
  const char* k = "ImplementationOptions";
  if (!CheckNonNegative(k, "sample_period", sample_period, error) || !CheckNonNegative(k, "delay", delay, error)) {
    return false;
  }
  if (delay > sample_period) {
    return Violation(k, "delay", FormatShortest(delay),
                     "0 <= delay <= sample_period = " + FormatShortest(sample_period) + " (0 when continuous)", error);
  }
  if (u_max.size() > 0) {
    if (u_max.size() != num_inputs) {
      return Violation(k, "u_max", FormatVector(u_max), "one bound per input (" + std::to_string(num_inputs) + ")", error);
    }
    if (!(u_max.array() > 0.0).all()) {
      return Violation(k, "u_max", u_max.size() == 1 ? FormatShortest(u_max(0)) : FormatVector(u_max),
                       "every bound > 0 (or none)", error);
    }
  }
  if (noise_std.size() > 0) {
    if (noise_std.size() != 2 * n) {
      return Violation(k, "noise_std", FormatVector(noise_std),
                       "2n = " + std::to_string(2 * n) + " deviations (q1..qn, v1..vn)", error);
    }
    if (!noise_std.allFinite() || !(noise_std.array() >= 0.0).all()) {
      return Violation(k, "noise_std", FormatVector(noise_std), "every deviation finite and >= 0", error);
    }
    if (noisy() && !sampled()) {
      return Violation(k, "noise_std", FormatVector(noise_std),
                       "noise only with sample_period > 0 (the law reads the state at samples)", error);
    }
  }
  return true;
}

std::uint64_t PointSeed(std::uint64_t seed, std::uint64_t index) {
  auto mix = [](std::uint64_t z) {  // splitmix64
    z += 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  };
  return mix(mix(seed) ^ index);
}

}  // namespace hytrack
