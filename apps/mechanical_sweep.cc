#include "mechanical_sweep.h"

#include <iostream>
#include <tuple>
#include <vector>

#include "hytrack/scenario/mechanical_scenario.h"
#include "hytrack/scenario/mechanical_sweep.h"
#include "hytrack/scenario/sweep_definition.h"
#include "scenario_input.h"
#include "sweep_session.h"

namespace hytrack::app {

int RunMechanicalSweepCommand(const SweepCommandOptions& o, const std::string& text, int rank, int ranks) {
  std::ostream& err = std::cerr;
  const bool root = rank == 0;
  MechanicalSweepOptions options;
  std::vector<std::string> fixed_sets;  // --set KEY=WORD as given
  try {
    if (!o.x1.empty() || !o.x2.empty()) {
      throw std::invalid_argument("--x1/--x2 name the 1-DOF initial state; an n-DOF sweep takes --set x0.q.I=LO:HI:N and x0.v.I");
    }
    for (const std::string& s : o.sets) {
      // KEY=WORD (solver.method=bdf): the same at every point; KEY=LO:HI:N or KEY=NUMBER: an axis.
      const std::size_t eq = s.find('=');
      if (eq != std::string::npos && s.find(':', eq) == std::string::npos) {
        const std::vector<ScenarioOverride> one = ParseSetArguments({s});
        if (!one[0].text.empty()) {
          options.fixed.push_back(one[0]);
          fixed_sets.push_back(s);
          continue;
        }
      }
      options.axes.push_back(SweepAxis::Parse(s));
    }
    if (options.axes.empty()) throw std::invalid_argument("an n-DOF sweep needs at least one --set KEY=LO:HI:N");
    options.threads = o.threads;
    if (!o.method.empty()) options.method = ParseIntegrationMethod(o.method);
    std::string error;
    if (!options.IsValid(&error)) throw std::invalid_argument(error);
    // The base scenario, with the method the sweep uses, is valid.
    std::vector<ScenarioOverride> method = options.fixed;
    if (!o.method.empty()) method.emplace_back("solver.method", o.method);
    MechanicalScenario base = LoadMechanicalScenario(text, o.scenario, method);
    if (!o.controllers.empty()) {
      try {
        base.SelectLaws(o.controllers);
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument("--" + std::string(e.what()));
      }
    }
    for (const MechanicalScenario::Law& l : base.laws) options.controllers.push_back(l.name);
    // An axis whose key cannot be set in this scenario (a key the scenario format does not have,
    // a law it does not list, an index past a list's end) would make every point invalid:
    // refused here, with the key's own message. The base scenario loaded, so an unknown key is
    // the axis's.
    for (const SweepAxis& a : options.axes) {
      std::vector<ScenarioOverride> one = method;
      one.emplace_back(a.key, a.lo);
      try {
        LoadMechanicalScenario(text, o.scenario, one);
      } catch (const ScenarioFileError& e) {
        const std::string what = e.what();
        if (what.find(": --set " + a.key + " = ") != std::string::npos || what.find("(unknown key)") != std::string::npos) {
          throw std::invalid_argument(what);
        }
      } catch (const std::exception&) {
        // a value that makes this point invalid: an invalid_input row, as for any point
      }
    }
  } catch (const std::invalid_argument& e) {
    if (root) err << "hytrack sweep: " << e.what() << "\n";
    return 2;
  }
  SweepDefinition definition;
  definition.kind = "n-dof";
  definition.scenario_file = o.scenario;
  definition.scenario = text;
  definition.axes = options.axes;
  definition.fixed = fixed_sets;
  definition.controllers = options.controllers;
  definition.method = o.method;
  definition.version = HytrackVersion();
  try {
    if (!o.part.empty()) std::tie(definition.part, definition.parts) = ParsePart(o.part);
  } catch (const std::invalid_argument& e) {
    if (root) err << "hytrack sweep: " << e.what() << "\n";
    return 2;
  }
  const SweepPointRunner run = [&](const std::vector<long>& points,
                                   const std::function<void(long, const std::string&)>& deliver,
                                   const std::function<bool()>& keep_going) {
    std::string rows;
    long in_point = 0;
    RunMechanicalSweep(
        text, o.scenario, options, points,
        [&](const MechanicalSweepRow& r) {
          rows += MechanicalSweepCsvLine(r);
          if (++in_point == static_cast<long>(options.controllers.size())) {
            deliver(r.point, rows);
            rows.clear();
            in_point = 0;
          }
        },
        keep_going);
  };
  return RunSweepSession(o, definition, run, rank, ranks);
}

}  // namespace hytrack::app
