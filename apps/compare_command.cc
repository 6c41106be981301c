#include "compare_command.h"

#include <filesystem>
#include <iostream>
#include <stdexcept>

#include <CLI/CLI.hpp>

#include "atomic_file.h"
#include "comparison_report.h"
#include "figure_writer.h"
#include "hytrack/controllers/controller_registry.h"
#include "hytrack/scenario/comparison.h"

namespace hytrack::app {

CLI::App* AddCompareCommand(CLI::App& app, CompareOptions* o) {
  CLI::App* cmd = app.add_subcommand(
      "compare",
      "Run every controller on the same scenario (default: the paper's Section V bouncing ball),\n"
      "print a comparison, write summary.json, one CSV per controller and Figures 2-3.");
  cmd->add_option("--out", o->out, "output directory")->capture_default_str();
  std::string names;
  for (const std::string& n : ControllerRegistry::BuiltIn().Names()) names += " " + n;
  cmd->add_option("--controllers", o->controllers, "comma-separated laws, from:" + names)
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--t-end", o->t_end, "horizon [s], > 0")->capture_default_str();
  cmd->add_option("--dt", o->dt, "output grid step [s], > 0")->capture_default_str();
  cmd->add_option("--rtol", o->rtol, "CVODE relative tolerance, > 0")->capture_default_str();
  cmd->add_option("--atol", o->atol, "CVODE absolute tolerance, > 0")->capture_default_str();
  cmd->add_option("--method", o->method, "CVODE method: adams (non-stiff) or bdf (stiff)")
      ->capture_default_str();
  cmd->add_option("--reference", o->reference,
                  "reference source: integrated (as in (6)) or analytic (closed form (15))")
      ->capture_default_str();
  cmd->add_flag("--no-plots", o->no_plots, "write the figure scripts and data but do not render");
  return cmd;
}

int RunCompare(const CompareOptions& o) {
  Scenario scenario = Scenario::Paper();
  try {
    scenario.t_end = o.t_end;
    scenario.solver.output_dt = o.dt;
    scenario.solver.rtol = o.rtol;
    scenario.solver.atol = o.atol;
    scenario.solver.method = ParseIntegrationMethod(o.method);
    scenario.reference_source = ParseReferenceSource(o.reference);
    const ControllerSpec base = scenario.controllers.front();
    scenario.controllers.clear();
    for (const std::string& name : o.controllers) scenario.controllers.push_back({name, base.gains});
    std::string error;
    if (!scenario.IsValid(&error)) throw std::invalid_argument(error);
    if (!(o.dt > 0.0)) throw std::invalid_argument("--dt = " + std::to_string(o.dt) + ". Violated constraint: dt > 0.");
  } catch (const std::invalid_argument& e) {
    std::cerr << "hytrack compare: " << e.what() << "\n";
    return 2;
  }

  const std::vector<ControllerRun> runs = RunComparison(scenario);
  std::cout << "Scenario '" << scenario.name << "': t in [" << scenario.t0 << ", " << scenario.t_end
            << "], x(0) = (" << scenario.x0(0) << ", " << scenario.x0(1) << "), reference "
            << ToString(scenario.reference_source) << ", " << ToString(scenario.solver.method)
            << " rtol = " << scenario.solver.rtol << ", atol = " << scenario.solver.atol << "\n\n"
            << ComparisonTable(runs);

  try {
    const std::filesystem::path dir(o.out);
    std::filesystem::create_directories(dir);
    for (const ControllerRun& run : runs) WriteFileAtomically(dir / (run.spec.name + ".csv"), ArcCsv(run));
    const std::string note = FigureWriter(dir).Write(runs, !o.no_plots);
    WriteFileAtomically(dir / "summary.json", SummaryJson(scenario, runs).dump(2) + "\n");
    if (!note.empty()) std::cerr << note;
    std::cout << "\nwrote " << (dir / "summary.json").string() << ", " << runs.size()
              << " CSV files and figures in " << dir.string() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "hytrack compare: " << e.what() << "\n";
    return 4;
  }
  for (const ControllerRun& run : runs) {
    if (!run.result.ReachedEnd()) return 3;
  }
  return 0;
}

}  // namespace hytrack::app
