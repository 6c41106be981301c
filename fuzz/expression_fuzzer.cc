// libFuzzer harness for muparser expressions as hytrack uses them: parse with the constants and
// variables of a scenario, then evaluate on a few states and pieces.

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "hytrack/models/expression_force.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const hytrack::ExpressionForce f(text, {{"G", 10.0}, {"k", 4.0}},
                                     hytrack::BreakpointSchedule{{0.0, 2.0}, 3.0});
    for (double t : {0.0, 1.0, 2.5, 100.0}) {
      try {
        (void)f.Value(t, 0.5, -1.0, f.Piece(t, t));
      } catch (const std::runtime_error&) {
      }
    }
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
