#include "simulate_command.h"

#include <CLI/CLI.hpp>

namespace hytrack::app {

CLI::App* AddSimulateCommand(CLI::App& app, CompareOptions* o) {
  CLI::App* cmd = app.add_subcommand(
      "simulate",
      "Run one scenario file (every controller it lists) and write summary.json, the CSVs and\n"
      "the figures, as `compare` does.");
  o->out = "out/simulate";
  cmd->add_option("FILE", o->scenario, "YAML scenario file")->required()->check(CLI::ExistingFile);
  AddRunOptions(cmd, o);
  return cmd;
}

int RunSimulate(const CompareOptions& o) { return RunCompare(o, "simulate"); }

}  // namespace hytrack::app
