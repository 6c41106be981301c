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
  /// A guess q for --solve-impact-configuration: print the q* on the constraint near it instead
  /// of the checks. Empty: the checks.
  std::vector<double> impact_guess;
};

CLI::App* AddCheckCommand(CLI::App& app, CheckOptions* options);

/// Prints which of Theorem 2's conditions hold: for each law (12), P = Pᵀ ≻ 0 and the LMI (13)
/// with the guaranteed decay rate; for the reference over the horizon, Assumption 1 (non-Zeno,
/// bounded, inf |r| > 0, bounded u_ff). Exit 0 when all hold, 1 when one does not, 2 on bad
/// input. With an impact guess: q* with g_N(q*) = 0 near it, W(q*) and a reference line that
/// uses it; exit 0 when found, 1 when not.
int RunCheck(const CheckOptions& options);

}  // namespace hytrack::app
