#include "hytrack/solver/simulator_options.h"

#include <stdexcept>

#include "hytrack/models/validation.h"

namespace hytrack {

std::string ToString(IntegrationMethod method) {
  switch (method) {
    case IntegrationMethod::kBdf:
      return "bdf";
    case IntegrationMethod::kAffine:
      return "affine";
    default:
      return "adams";
  }
}

IntegrationMethod ParseIntegrationMethod(const std::string& text) {
  if (text == "adams") return IntegrationMethod::kAdams;
  if (text == "bdf") return IntegrationMethod::kBdf;
  if (text == "affine") return IntegrationMethod::kAffine;
  throw std::invalid_argument("method = '" + text +
                              "'. Violated constraint: method is adams, bdf or affine.");
}

std::string ToString(SwitchingRule rule) {
  switch (rule) {
    case SwitchingRule::kStop:
      return "stop";
    case SwitchingRule::kSmooth:
      return "smooth";
    default:
      return "filippov";
  }
}

SwitchingRule ParseSwitchingRule(const std::string& text) {
  if (text == "filippov") return SwitchingRule::kFilippov;
  if (text == "stop") return SwitchingRule::kStop;
  if (text == "smooth") return SwitchingRule::kSmooth;
  throw std::invalid_argument("switching = '" + text +
                              "'. Violated constraint: switching is filippov, stop or smooth.");
}

bool SimulatorOptions::IsValid(std::string* error) const {
  const char* kStruct = "SimulatorOptions";
  if (!CheckPositive(kStruct, "rtol", rtol, error) || !CheckPositive(kStruct, "atol", atol, error) ||
      !CheckNonNegative(kStruct, "max_step", max_step, error) ||
      !CheckNonNegative(kStruct, "min_step", min_step, error) ||
      !CheckNonNegative(kStruct, "output_dt", output_dt, error) ||
      !CheckPositive(kStruct, "zeno_height", zeno_height, error) ||
      !CheckPositive(kStruct, "chattering_window", chattering_window, error) ||
      !CheckPositive(kStruct, "smoothing_width", smoothing_width, error) ||
      !CheckNonNegative(kStruct, "sliding_stabilization", sliding_stabilization, error)) {
    return false;
  }
  if (rtol < 1e-15) {
    return Violation(kStruct, "rtol", FormatShortest(rtol), "rtol >= 1e-15 (machine precision)",
                     error);
  }
  if (max_steps <= 0) {
    return Violation(kStruct, "max_steps", std::to_string(max_steps), "max_steps > 0", error);
  }
  if (max_step > 0.0 && min_step > max_step) {
    return Violation(kStruct, "min_step", FormatShortest(min_step), "min_step <= max_step", error);
  }
  if (max_events <= 0) {
    return Violation(kStruct, "max_events", std::to_string(max_events), "max_events > 0", error);
  }
  if (chattering_switches <= 0) {
    return Violation(kStruct, "chattering_switches", std::to_string(chattering_switches),
                     "chattering_switches > 0", error);
  }
  if (method == IntegrationMethod::kAffine && switching == SwitchingRule::kSmooth) {
    return Violation(kStruct, "switching", "smooth",
                     "switching is filippov or stop with method affine (the blended law is not "
                     "affine: use bdf)",
                     error);
  }
  return true;
}

}  // namespace hytrack
