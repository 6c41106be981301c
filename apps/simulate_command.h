#pragma once

#include "compare_command.h"

namespace CLI {
class App;
}

namespace hytrack::app {

/// Adds the `simulate FILE` subcommand: `compare` with a required scenario file and the same
/// options (--set, --controllers, --t-end, --dt, --method, --reference, …); `options` must
/// outlive the parse. Its --out defaults to out/simulate.
CLI::App* AddSimulateCommand(CLI::App& app, CompareOptions* options);

/// Runs the scenario's controllers and writes what `compare` writes. Exit codes as RunCompare.
int RunSimulate(const CompareOptions& options);

}  // namespace hytrack::app
