#include "hytrack/models/expression_error.h"

#include <algorithm>
#include <cctype>
#include <regex>

namespace hytrack {

std::string DescribeExpressionError(const std::string& message, const std::string& token,
                                    int position, const std::string& variables) {
  const std::string at = " (at character " + std::to_string(position + 1) + ")";
  const bool identifier =
      !token.empty() && (std::isalpha(static_cast<unsigned char>(token[0])) || token[0] == '_') &&
      std::all_of(token.begin(), token.end(),
                  [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
  // muparser says "Unexpected token "G" found at position 1." for a name it does not know.
  if (identifier && message.find("Unexpected token") != std::string::npos) {
    return "'" + token + "' is not defined" + at + ": declare it under constants: in the scenario (constants: {" +
           token + ": 10}) or use one of " + variables;
  }
  // The position once, as a 1-based character.
  std::string text = std::regex_replace(message, std::regex(" (found )?at (expression )?position [0-9]+"), "");
  while (!text.empty() && (text.back() == '.' || text.back() == ' ')) text.pop_back();
  return text + at;
}

}  // namespace hytrack
