// hytrack: the command line of the hytrack framework.

#include <iostream>

#include <CLI/CLI.hpp>

#include "check_command.h"
#include "compare_command.h"
#include "keys_command.h"
#include "simulate_command.h"
#include "sweep_command.h"
#include "sweep_merge_command.h"

int main(int argc, char** argv) {
  CLI::App app{
      "hytrack: simulate mechanical systems with a unilateral constraint and dissipative impacts,\n"
      "and compare tracking controllers for them (Biemond et al., law (12))."};
  app.require_subcommand(1);
  hytrack::app::CompareOptions compare;
  hytrack::app::CompareOptions simulate;
  hytrack::app::CheckOptions check;
  hytrack::app::SweepCommandOptions sweep;
  hytrack::app::SweepMergeOptions merge;
  hytrack::app::KeysOptions keys;
  CLI::App* compare_cmd = hytrack::app::AddCompareCommand(app, &compare);
  CLI::App* simulate_cmd = hytrack::app::AddSimulateCommand(app, &simulate);
  CLI::App* check_cmd = hytrack::app::AddCheckCommand(app, &check);
  CLI::App* sweep_cmd = hytrack::app::AddSweepCommand(app, &sweep);
  CLI::App* merge_cmd = hytrack::app::AddSweepMergeCommand(app, &merge);
  CLI::App* keys_cmd = hytrack::app::AddKeysCommand(app, &keys);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    if (compare_cmd->parsed()) return hytrack::app::RunCompare(compare);
    if (simulate_cmd->parsed()) return hytrack::app::RunSimulate(simulate);
    if (check_cmd->parsed()) return hytrack::app::RunCheck(check);
    if (sweep_cmd->parsed()) return hytrack::app::RunSweepCommand(sweep);
    if (merge_cmd->parsed()) return hytrack::app::RunSweepMerge(merge);
    if (keys_cmd->parsed()) return hytrack::app::RunKeys(keys);
  } catch (const std::exception& e) {
    std::cerr << "hytrack: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
