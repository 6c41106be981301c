// libFuzzer harness: any text given as a scenario file is either built into a Scenario or
// rejected with a ScenarioFileError; nothing else may escape, crash, leak or trip a sanitizer.
// A scenario that builds has its forces evaluated, as a run would.

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "hytrack/scenario/scenario_document.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const hytrack::Scenario s = hytrack::ScenarioDocument::FromText(text, "fuzz.yaml").Build();
    std::string error;
    (void)s.IsValid(&error);
    for (double t : {0.0, 0.5, 3.0, 1e6}) {
      try {
        (void)s.plant->force().Value(t, s.x0(0), s.x0(1), s.plant->force().Piece(t, t));
        if (s.feedforward) (void)s.feedforward->Value(t, 0.0, 0.0, s.feedforward->Piece(t, t));
        (void)s.plant->force().NextBreakpoint(t);
      } catch (const std::runtime_error&) {
        // an expression that fails to evaluate: the simulator reports it as a model failure
      }
    }
  } catch (const hytrack::ScenarioFileError&) {
    // rejected with key, value, rule and line: the expected outcome for bad input
  }
  return 0;
}
