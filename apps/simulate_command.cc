#include "simulate_command.h"

#include <CLI/CLI.hpp>

#include "compare_command.h"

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
  AddProgressIntervalOption(cmd, &o->progress_interval);
  AddAllowUnverifiedFlag(cmd, &o->allow_unverified);
  return cmd;
}

int RunSimulate(const SimulateOptions& o) {
  CompareOptions c;  // nothing given beyond the file, --set and the output options
  c.scenario = o.scenario;
  c.sets = o.sets;
  c.out = o.out;
  c.no_plots = o.no_plots;
  c.allow_unverified = o.allow_unverified;
  c.progress_interval = o.progress_interval;
  return RunCompare(c, "simulate");
}

}  // namespace hytrack::app
