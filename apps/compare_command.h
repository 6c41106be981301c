#pragma once

#include <set>
#include <string>
#include <vector>

#include "hytrack/scenario/comparison.h"

namespace CLI {
class App;
}

namespace hytrack::app {

/// Options of `hytrack compare`. Without --scenario the scenario is the paper's Section V
/// example; the other options, when given, replace the scenario's values.
struct CompareOptions {
  std::string scenario;                  ///< YAML scenario file; empty = embedded default
  std::vector<std::string> sets;         ///< KEY=VALUE overrides of scenario keys
  std::string out = "out/compare";
  std::vector<std::string> controllers;  ///< empty = the scenario's (pd, ideal, dissipative)
  double t_end = 30.0;
  double dt = 0.01;
  double rtol = 1e-10;
  double atol = 1e-10;
  std::string method = "adams";
  std::string switching = "filippov";
  std::string reference = "integrated";
  /// Output formats besides the CSVs (always written): "mat" adds results.mat (MATLAB).
  std::vector<std::string> formats;
  bool no_plots = false;
  bool allow_unverified = false;
  double progress_interval = 5.0;  ///< [s] between progress lines when stderr is not a terminal
  std::set<std::string> given;  ///< which of the options above were on the command line
};

/// Adds the `compare` subcommand to `app`; `options` must outlive the parse.
CLI::App* AddCompareCommand(CLI::App& app, CompareOptions* options);

/// Adds the options `compare` and `simulate` share (everything but the scenario file) to `cmd`.
void AddRunOptions(CLI::App* cmd, CompareOptions* options);

/// Runs the comparison; returns the process exit code (0 ok, 2 bad input, 3 a run ended early,
/// 4 output could not be written, 130 / 143 stopped by SIGINT / SIGTERM with the output of the
/// runs so far written). Messages go to stderr, prefixed "hytrack <command>:", the
/// table to stdout. `simulate` is this with a required scenario file.
int RunCompare(const CompareOptions& options, const std::string& command = "compare");

/// Adds --progress-interval to a command.
void AddProgressIntervalOption(CLI::App* cmd, double* interval);

/// Adds --allow-unverified (Theorem 2's gate, see GateTheoremTwo()) to a command.
void AddAllowUnverifiedFlag(CLI::App* cmd, bool* allow_unverified);

/// What RunAndReport() writes besides the runs.
struct ReportOptions {
  std::string out = "out/compare";  ///< output directory, replaced as a whole
  bool render = true;               ///< render the figures (gnuplot) or only write their scripts
  bool mat = false;                 ///< also write results.mat (MATLAB, matio)
  double progress_interval = 5.0;   ///< [s] between progress lines when stderr is not a terminal
};

/// Runs every controller of `scenario`, prints the comparison table and writes summary.json, one
/// CSV and one event log per controller and the figures into `options.out`, replaced as a whole
/// (StagedDirectory, opened before the runs so that an unusable --out fails at once). The rows
/// and events are streamed into the staging directory while the runs go (ArcStreamWriter), so
/// memory stays flat in the horizon; a run that takes more than 2 s reports progress on stderr.
/// SIGINT or SIGTERM ends the current run with status `interrupted`, skips the laws after it
/// (summary.json's "not_run") and writes what was computed. Returns 0, 3 (a run ended early),
/// 4 (output not written) or InterruptGuard::ExitCode() (130 for SIGINT, 143 for SIGTERM).
int RunAndReport(const Scenario& scenario, const ReportOptions& options, const std::string& command);

}  // namespace hytrack::app
