#pragma once

#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace hytrack::app {

struct CheckOptions {
  std::string scenario;           ///< YAML scenario file; empty = the embedded default
  std::vector<std::string> sets;  ///< KEY=VALUE overrides
};

CLI::App* AddCheckCommand(CLI::App& app, CheckOptions* options);

/// Prints which of Theorem 2's conditions hold: for each law (12), P = Pᵀ ≻ 0 and the LMI (13)
/// with the guaranteed decay rate; for the reference over the horizon, Assumption 1 (non-Zeno,
/// bounded, inf |r| > 0, bounded u_ff). Exit 0 when all hold, 1 when one does not, 2 on bad
/// input.
int RunCheck(const CheckOptions& options);

}  // namespace hytrack::app
