#pragma once

#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace hytrack::app {

/// Options of `hytrack compare`; defaults are the paper's Section V scenario.
struct CompareOptions {
  std::string out = "out/compare";
  std::vector<std::string> controllers = {"pd", "ideal", "dissipative"};
  double t_end = 30.0;
  double dt = 0.01;
  double rtol = 1e-10;
  double atol = 1e-10;
  std::string method = "adams";
  std::string reference = "integrated";
  bool no_plots = false;
};

/// Adds the `compare` subcommand to `app`; `options` must outlive the parse.
CLI::App* AddCompareCommand(CLI::App& app, CompareOptions* options);

/// Runs the comparison; returns the process exit code (0 ok, 2 bad input, 3 a run ended early,
/// 4 output could not be written). Messages go to stderr, the table to stdout.
int RunCompare(const CompareOptions& options);

}  // namespace hytrack::app
