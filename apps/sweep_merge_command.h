#pragma once

#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace hytrack::app {

/// Options of `hytrack sweep-merge`.
struct SweepMergeOptions {
  std::vector<std::string> parts;  ///< the part directories (`hytrack sweep --part K/N --out DIR`)
  std::string out = "out/sweep";
  bool no_plots = false;
};

CLI::App* AddSweepMergeCommand(CLI::App& app, SweepMergeOptions* options);

/// Joins the N parts of one sweep into the sweep.csv, heat maps and curves an undivided run
/// writes, byte for byte (SweepOutput). Refused (exit 2, nothing written) when a directory is
/// not a complete part, when parts come from different sweeps (the first difference named),
/// or when a part is missing or given twice. Exit 4 when a part's rows are not its points or
/// the output cannot be written.
int RunSweepMerge(const SweepMergeOptions& options);

}  // namespace hytrack::app
