#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "hytrack/scenario/scenario_document.h"

namespace hytrack::app {

/// The scenario file `file` — or, when `file` is empty, the embedded default (the paper's
/// Section V scenario, identical to Scenario::Paper()) — as a document.
/// @throws ScenarioFileError when the file cannot be read or is not YAML.
ScenarioDocument LoadScenarioDocument(const std::string& file);

/// Parses --set arguments "KEY=VALUE" into overrides.
/// @throws std::invalid_argument naming the argument.
std::vector<ScenarioOverride> ParseSetArguments(const std::vector<std::string>& sets);

/// One line per controller of `scenario` whose law claims Theorem 2 but whose P, k_p, k_d fail
/// its conditions: "controller 'NAME' (k_p = …, k_d = …): <the failed condition>". Empty when
/// all hold.
std::vector<std::string> TheoremTwoViolations(const Scenario& scenario);

/// Theorem 2's conditions (P = Pᵀ ≻ 0 and the LMI (13)) for every controller of `scenario` that
/// requires them. Each failure is reported on `err` naming the controller and the condition:
/// as an error (returns false) or, with `allow_unverified`, as a warning (returns true).
bool GateTheoremTwo(const Scenario& scenario, bool allow_unverified, const std::string& command,
                    std::ostream& err);

}  // namespace hytrack::app
