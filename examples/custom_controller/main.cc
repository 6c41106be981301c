// Your own law next to the built-in ones: register it by name, then every facility knows it.
#include <cstdio>
#include <memory>

#include <hytrack/controllers/controller_registry.h>
#include <hytrack/scenario/comparison.h>

#include "hysteresis_law.h"

int main() {
  hytrack::ControllerRegistry::Global().Register(
      "hysteresis", "law (12) with a 10 % hysteresis band on its switching",
      [](const hytrack::LawSetup& setup) { return std::make_shared<HysteresisLaw>(setup, 0.1); });

  hytrack::Scenario scenario = hytrack::Scenario::Paper();  // Section V, x(0) = (2, 10)
  scenario.SelectControllers({"pd", "ideal", "dissipative", "hysteresis"});
  std::printf("%-12s %-5s %-10s %-12s %-8s\n", "law", "conv", "d_eps end", "impacts r/x", "switches");
  for (const hytrack::ControllerRun& run : hytrack::RunComparison(scenario)) {
    std::printf("%-12s %-5s %-10.2e %2ld/%-9ld %-8ld\n", run.spec.name.c_str(),
                run.evaluation.converged ? "yes" : "no", run.evaluation.d_eps_final,
                run.evaluation.reference_impact_count, run.evaluation.plant_impact_count,
                run.result.arc.Count(hytrack::EventKind::kModeSwitch));
  }
}
