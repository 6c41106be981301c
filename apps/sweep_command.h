#pragma once

#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace hytrack::app {

/// Options of `hytrack sweep`.
struct SweepCommandOptions {
  std::string scenario;            ///< YAML scenario file; empty = the embedded default
  std::string x1;                  ///< LO:HI:N of x1(0); empty = the scenario's
  std::string x2;                  ///< LO:HI:N of x2(0); empty = the scenario's
  std::vector<std::string> sets;   ///< KEY=LO:HI:N (or KEY=VALUE), repeatable
  std::vector<std::string> controllers;  ///< empty = the scenario's
  std::string method;              ///< adams, bdf or affine; empty = the scenario's
  int threads = 1;
  std::string out = "out/sweep";
  bool no_plots = false;
  std::vector<std::string> formats;  ///< csv (always), mat: sweep.mat as well
  bool allow_unverified = false;
  bool resume = false;             ///< continue the journal <out>.journal
  std::string part;                ///< "K/N": the K-th of N shares of the grid; empty = all
  double progress_interval = 5.0;  ///< [s] between progress lines when stderr is not a terminal
};

CLI::App* AddSweepCommand(CLI::App& app, SweepCommandOptions* options);

/// Runs the sweep and writes DIR/sweep.csv (one row per point and controller, in grid order),
/// the heat-map data roa_<law>.dat and figures when x1(0) and x2(0) are the only swept axes.
/// Under `mpirun -np N` (when built with MPI) the points are split across the ranks and rank 0
/// writes the same files. Every finished point is journaled (RunSweepSession), so --resume
/// continues a killed sweep and --part K/N runs one share of it. Exit 0 ok, 2 bad input or a
/// refused journal, 4 output not written, 130/143 after SIGINT/SIGTERM.
int RunSweepCommand(const SweepCommandOptions& options);

}  // namespace hytrack::app
