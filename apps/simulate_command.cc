#include "simulate_command.h"

#include <iostream>
#include <stdexcept>

#include <CLI/CLI.hpp>

#include "compare_command.h"
#include "scenario_input.h"

namespace hytrack::app {

CLI::App* AddSimulateCommand(CLI::App& app, SimulateOptions* o) {
  CLI::App* cmd = app.add_subcommand(
      "simulate",
      "Run one scenario file (every controller it lists) and write summary.json, the CSVs and\n"
      "the figures, as `compare` does.");
  cmd->add_option("FILE", o->scenario, "YAML scenario file")->required()->check(CLI::ExistingFile);
  cmd->add_option("--set", o->sets, "KEY=VALUE: override a numeric scenario key (repeatable)");
  cmd->add_option("--out", o->out, "output directory (replaced as a whole)")->capture_default_str();
  cmd->add_flag("--no-plots", o->no_plots, "write the figure scripts and data but do not render");
  cmd->add_flag("--allow-unverified", o->allow_unverified,
                "run laws whose P, k_p, k_d violate Theorem 2's conditions (with a warning)");
  return cmd;
}

int RunSimulate(const SimulateOptions& o) {
  Scenario scenario;
  try {
    scenario = LoadScenarioDocument(o.scenario).Build(ParseSetArguments(o.sets));  // valid by construction
  } catch (const std::invalid_argument& e) {
    std::cerr << "hytrack simulate: " << e.what() << "\n";
    return 2;
  }
  if (!GateTheoremTwo(scenario, o.allow_unverified, "simulate", std::cerr)) return 2;
  return RunAndReport(scenario, o.out, !o.no_plots, "simulate");
}

}  // namespace hytrack::app
