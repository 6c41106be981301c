#pragma once

/// @file
/// The one validation path of every options and parameter struct: each check writes
/// "Struct::field = value. Violated constraint: rule." and returns false when the rule fails.

#include <stdexcept>
#include <string>

#include <Eigen/Core>

namespace hytrack {

/// Decimal text that reads back as exactly `value`, with 15 significant digits when they suffice
/// (0.2, not 0.20000000000000001; 10, not 1e+01), else 16 or 17; used in messages and files.
std::string FormatShortest(double value);
/// "[a, b, c]" with FormatShortest entries.
std::string FormatVector(const Eigen::VectorXd& x);

/// Each check returns true when `value` satisfies its rule, otherwise false with
/// "owner::field = value. Violated constraint: rule." in *error (when error is not null).
bool CheckFinite(const char* owner, const char* field, double value, std::string* error);
bool CheckPositive(const char* owner, const char* field, double value, std::string* error);
bool CheckNonNegative(const char* owner, const char* field, double value, std::string* error);
/// lo < value ≤ hi.
bool CheckInHalfOpen(const char* owner, const char* field, double value, double lo, double hi,
                     std::string* error);
/// Writes the standard message for an arbitrary rule and returns false.
bool Violation(const char* owner, const char* field, const std::string& value,
               const std::string& rule, std::string* error);

/// The parts of a message in the standard form "[PREFIX]FIELD = VALUE. Violated constraint:
/// RULE." (as Violation() writes it, the owner's "Owner::" part of FIELD): false when `message`
/// is not of that form. RULE comes without its final period.
bool SplitViolation(const std::string& message, std::string* field, std::string* value, std::string* rule);

/// Calls `parameters.IsValid(&error)` and throws std::invalid_argument(error) when it fails.
template <typename Parameters>
void ThrowIfInvalid(const Parameters& parameters) {
  std::string error;
  if (!parameters.IsValid(&error)) throw std::invalid_argument(error);
}

}  // namespace hytrack
