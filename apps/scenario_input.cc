#include "scenario_input.h"

#include <ostream>
#include <regex>
#include <sstream>
#include <stdexcept>

#include "hytrack/models/validation.h"
#include "hytrack/scenario/sweep.h"

namespace hytrack::app {

ScenarioDocument LoadScenarioDocument(const std::string& file) {
  if (file.empty()) return ScenarioDocument::FromText("", "(embedded paper scenario)");
  return ScenarioDocument::FromFile(file);
}

std::vector<ScenarioOverride> ParseSetArguments(const std::vector<std::string>& sets) {
  std::vector<ScenarioOverride> overrides;
  for (const std::string& text : sets) {
    const std::size_t eq = text.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw std::invalid_argument("--set '" + text + "'. Violated constraint: KEY=VALUE.");
    }
    const std::string value = text.substr(eq + 1);
    if (std::regex_match(value, std::regex(R"([^:\s\[\]{}]+:[^:\s\[\]{}]+:[^:\s\[\]{}]+)"))) {
      throw std::invalid_argument("--set '" + text +
                                  "'. Violated constraint: a single VALUE (ranges LO:HI:N belong to `hytrack sweep`).");
    }
    ScenarioOverride o;
    o.key = text.substr(0, eq);
    std::size_t used = 0;
    try {
      o.value = std::stod(value, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    // Not a number: a word such as synthesize, bdf or analytic, checked by the scenario as the
    // same word in the file would be.
    if (value.empty() || used != value.size()) o.text = value.empty() ? "''" : value;
    overrides.push_back(o);
  }
  return overrides;
}

namespace {

// A law whose gains fail Theorem 2's conditions: the condition, and what would satisfy it.
struct GainViolation {
  std::string what, remedy;
};

std::vector<GainViolation> GainViolations(const Scenario& scenario) {
  std::vector<GainViolation> violations;
  for (const ControllerSpec& c : scenario.controllers) {
    const std::optional<TheoremTwoReport> report = TheoremTwoConditions(scenario, c);
    if (!report || report->GainsHold()) continue;
    std::ostringstream v;
    v << "law '" << c.name << "' (k_p = " << FormatMatrix(c.gains.kp) << ", k_d = " << FormatMatrix(c.gains.kd)
      << "): " << report->FailedCondition();
    // The Lyapunov equation's P satisfies the LMI (13) for any Hurwitz gains; mode c's flow
    // condition and the jump condition depend on the gains and the impact map as well.
    const bool lmi_holds = report->p_min_eigenvalue > 0.0 && report->flow_max_eigenvalue < 0.0;
    violations.push_back({v.str(), lmi_holds ? "Choose P or the gains that satisfy it (gains.P, gains.Q, gains.kp, "
                                                "gains.kd; `hytrack check` shows every condition)"
                                              : "Synthesize P (gains.P: synthesize in the scenario, or --set "
                                                "gains.P=synthesize) or choose other gains"});
  }
  return violations;
}

}  // namespace

bool GateTheoremTwo(const Scenario& scenario, bool allow_unverified, const std::string& command,
                    std::ostream& err) {
  const std::vector<GainViolation> violations = GainViolations(scenario);
  for (const GainViolation& v : violations) {
    err << "hytrack " << command << ": " << (allow_unverified ? "warning" : "error") << ": " << v.what
        << ", so Theorem 2 does not guarantee tracking"
        << (allow_unverified ? "; running anyway (--allow-unverified)" : ". " + v.remedy + ", or pass --allow-unverified")
        << "\n";
  }
  return violations.empty() || allow_unverified;
}

std::vector<std::string> TheoremTwoViolations(const Scenario& scenario) {
  std::vector<std::string> violations;
  for (const GainViolation& v : GainViolations(scenario)) violations.push_back(v.what);
  return violations;
}

}  // namespace hytrack::app
