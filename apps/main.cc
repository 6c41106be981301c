// hytrack: the command line of the hytrack framework.

#include <iostream>

#include <CLI/CLI.hpp>

#include "compare_command.h"

int main(int argc, char** argv) {
  CLI::App app{
      "hytrack: simulate mechanical systems with a unilateral constraint and dissipative impacts,\n"
      "and compare tracking controllers for them (Biemond et al., law (12))."};
  app.require_subcommand(1);
  hytrack::app::CompareOptions compare;
  CLI::App* compare_cmd = hytrack::app::AddCompareCommand(app, &compare);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    if (compare_cmd->parsed()) return hytrack::app::RunCompare(compare);
  } catch (const std::exception& e) {
    std::cerr << "hytrack: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
