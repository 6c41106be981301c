// libFuzzer harness: any text given as a scenario file is either built into a Scenario or
// rejected with a ScenarioFileError; nothing else may escape, crash, leak or trip a sanitizer.
// A scenario that builds has its forces evaluated, as a run would, and a short run of each of
// its controllers, with the exact affine flow where it applies (else the scenario's method):
// whatever the run meets, it must end with a status, not a crash or a sanitizer report.

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include <algorithm>

#include "hytrack/scenario/scenario_document.h"
#include "hytrack/solver/simulator.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const hytrack::Scenario s = hytrack::ScenarioDocument::FromText(text, "fuzz.yaml").Build();
    std::string error;
    (void)s.IsValid(&error);
    for (double t : {0.0, 0.5, 3.0, 1e6}) {
      try {
        Eigen::VectorXd h, u_ff;
        s.model->CalcBiasTerm(t, s.q0, s.v0, &h);
        (void)s.model->NextBreakpoint(t);
        if (s.reference) {
          s.reference->CalcFeedforward(t, s.reference->Piece(t, t), &u_ff);
          (void)s.reference->NextBreakpoint(t);
        }
      } catch (const std::runtime_error&) {
        // an expression that fails to evaluate: the simulator reports it as a model failure
      }
    }
    if (error.empty()) {
      hytrack::Scenario shortened = s;
      shortened.t_end = std::min(s.t_end, s.t0 + 3.0);
      hytrack::SimulatorOptions o = s.solver;
      o.max_steps = 20000;
      o.max_events = 2000;
      o.output_dt = 0.0;
      for (const hytrack::ControllerSpec& spec : s.controllers) {
        try {
          const hytrack::HybridProblem p = shortened.MakeProblem(spec);
          hytrack::SimulatorOptions run_options = o;
          if (p.IsAffine(nullptr)) run_options.method = hytrack::IntegrationMethod::kAffine;
          (void)hytrack::Simulator(run_options).Simulate(p);
        } catch (const std::invalid_argument&) {
          // a combination the simulator refuses with a message (e.g. an invalid law)
        }
      }
    }
  } catch (const hytrack::ScenarioFileError&) {
    // rejected with key, value, rule and line: the expected outcome for bad input
  }
  return 0;
}
