#include "hytrack/solver/implementation_options.h"

#include <cmath>

#include "hytrack/models/validation.h"

namespace hytrack {

bool ImplementationOptions::IsValid(std::string* error) const {
  const char* kStruct = "ImplementationOptions";
  if (!CheckNonNegative(kStruct, "sample_period", sample_period, error) ||
      !CheckNonNegative(kStruct, "delay", delay, error)) {
    return false;
  }
  if (delay > sample_period) {
    return Violation(kStruct, "delay", FormatShortest(delay),
                     "0 <= delay <= sample_period = " + FormatShortest(sample_period) +
                         " (0 when continuous)",
                     error);
  }
  if (!(u_max > 0.0) || std::isnan(u_max)) {
    return Violation(kStruct, "u_max", FormatShortest(u_max), "u_max > 0 (or none)", error);
  }
  if (!CheckNonNegative(kStruct, "noise_std[0]", noise_std(0), error) ||
      !CheckNonNegative(kStruct, "noise_std[1]", noise_std(1), error)) {
    return false;
  }
  if (noisy() && !sampled()) {
    return Violation(kStruct, "noise_std", "[" + FormatShortest(noise_std(0)) + ", " +
                                               FormatShortest(noise_std(1)) + "]",
                     "noise only with sample_period > 0 (the law reads the state at samples)",
                     error);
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
