#include "hytrack/models/expression_error.h"

#include <algorithm>
#include <cctype>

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
  // The position once, as a 1-based character: muparser's own "at position N" goes.
  std::string text = message;
  for (const char* phrase : {" found at position ", " at expression position ", " at position "}) {
    const std::size_t at = text.find(phrase);
    if (at == std::string::npos) continue;
    std::size_t end = at + std::string(phrase).size();
    while (end < text.size() && std::isdigit(static_cast<unsigned char>(text[end]))) ++end;
    text.erase(at, end - at);
  }
  while (!text.empty() && (text.back() == '.' || text.back() == ' ')) text.pop_back();
  return text + at;
}

}  // namespace hytrack
