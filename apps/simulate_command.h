#pragma once

#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace hytrack::app {

/// Options of `hytrack simulate FILE`.
struct SimulateOptions {
  std::string scenario;           ///< the YAML scenario file (required)
  std::vector<std::string> sets;  ///< KEY=VALUE overrides
  std::string out = "out/simulate";
  bool no_plots = false;
  bool allow_unverified = false;
  double progress_interval = 5.0;  ///< [s] between progress lines when stderr is not a terminal
};

CLI::App* AddSimulateCommand(CLI::App& app, SimulateOptions* options);

/// Runs the scenario's controllers and writes what `compare` writes. Exit codes as RunCompare.
int RunSimulate(const SimulateOptions& options);

}  // namespace hytrack::app
