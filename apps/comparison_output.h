#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "hytrack/scenario/comparison.h"

namespace hytrack::app {

/// What a comparison writes beside its runs' CSVs and event logs: the figures, summary.json and,
/// when asked, results.mat. The command line and Python's run(out=) write through it, so both
/// give the same files.
struct ComparisonOutput {
  bool render = true;  ///< render the figures with gnuplot (else only their scripts and data)
  bool mat = false;    ///< also write results.mat (MatFileWriter)
  std::vector<std::string> not_run;  ///< laws a signal kept from running (summary.json)

  /// Writes into `dir` (a staging directory holding every run's <law>.csv and
  /// <law>.events.csv). Returns notes for the user (e.g. gnuplot missing), empty when none.
  /// @throws std::runtime_error naming the file that cannot be written.
  std::string Write(const std::filesystem::path& dir, const Scenario& scenario,
                    const std::vector<ControllerRun>& runs) const;
};

/// Writes a run kept in memory (its arc and events) as <law>.csv and <law>.events.csv into
/// `dir`, exactly as the streamed run writes them.
/// @throws std::runtime_error naming the file that cannot be written.
void WriteRunFiles(const std::filesystem::path& dir, const Scenario& scenario, const ControllerRun& run);

}  // namespace hytrack::app
