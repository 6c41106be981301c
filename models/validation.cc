#include "hytrack/models/validation.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace hytrack {

std::string FormatShortest(double value) {
  char buffer[32];
  if (!std::isfinite(value)) {
    std::snprintf(buffer, sizeof buffer, "%.15g", value);  // inf, -inf, nan as printf writes them
    return buffer;
  }
  // %.15g is exact for most decimal inputs (0.1, 10, 1e-10); otherwise 16 or 17 digits.
  // std::to_chars with a precision is printf's %.*g (C++17 [charconv]), without its locale and
  // format parsing: sweeps write a few hundred thousand numbers a second.
  std::to_chars_result written{};
  for (int precision = 15; precision <= 17; ++precision) {
    written = std::to_chars(buffer, buffer + sizeof buffer - 1, value, std::chars_format::general, precision);
    double back = 0.0;
    std::from_chars(buffer, written.ptr, back);
    if (back == value) break;
  }
  return std::string(buffer, written.ptr);
}

std::string FormatVector(const Eigen::VectorXd& x) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < x.size(); ++i) s += (i ? ", " : "") + FormatShortest(x(i));
  return s + "]";
}

bool Violation(const char* owner, const char* field, const std::string& value,
               const std::string& rule, std::string* error) {
  if (error != nullptr) {
    *error = std::string(owner) + "::" + field + " = " + value + ". Violated constraint: " + rule +
             ".";
  }
  return false;
}

bool SplitViolation(const std::string& message, std::string* field, std::string* value, std::string* rule) {
  const std::size_t equals = message.find(" = ");
  const std::size_t at = message.find(". Violated constraint: ");
  if (equals == std::string::npos || at == std::string::npos || equals > at) return false;
  *field = message.substr(0, equals);
  *value = message.substr(equals + 3, at - equals - 3);
  *rule = message.substr(at + 23);
  if (!rule->empty() && rule->back() == '.') rule->pop_back();
  return true;
}

bool CheckFinite(const char* owner, const char* field, double value, std::string* error) {
  if (std::isfinite(value)) return true;
  return Violation(owner, field, FormatShortest(value), std::string(field) + " is finite", error);
}

bool CheckPositive(const char* owner, const char* field, double value, std::string* error) {
  if (std::isfinite(value) && value > 0.0) return true;
  return Violation(owner, field, FormatShortest(value), std::string(field) + " > 0 and finite", error);
}

bool CheckNonNegative(const char* owner, const char* field, double value, std::string* error) {
  if (std::isfinite(value) && value >= 0.0) return true;
  return Violation(owner, field, FormatShortest(value), std::string(field) + " >= 0 and finite", error);
}

bool CheckInHalfOpen(const char* owner, const char* field, double value, double lo, double hi,
                     std::string* error) {
  if (std::isfinite(value) && value > lo && value <= hi) return true;
  return Violation(owner, field, FormatShortest(value),
                   FormatShortest(lo) + " < " + field + " <= " + FormatShortest(hi), error);
}

}  // namespace hytrack
