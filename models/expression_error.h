#pragma once

/// @file
/// One readable message for an expression muparser refuses: one position, and for a name it does
/// not know, the hint to declare it under `constants:`.

#include <string>

namespace hytrack {

/// The reason an expression is invalid, from muparser's message `message` about `token` at the
/// 0-based position `position`, e.g. "'G' is not defined (at character 2): declare it under
/// constants: in the scenario (constants: {G: 10}) or use one of t, x1, x2". `variables` lists the
/// names the expression may use, for the hint.
std::string DescribeExpressionError(const std::string& message, const std::string& token,
                                    int position, const std::string& variables);

}  // namespace hytrack
