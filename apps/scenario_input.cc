#include "scenario_input.h"

#include <ostream>
#include <sstream>
#include <stdexcept>

#include "hytrack/controllers/controller_registry.h"
#include "hytrack/controllers/lmi.h"
#include "hytrack/scenario/sweep.h"

namespace hytrack::app {

ScenarioDocument LoadScenarioDocument(const std::string& file) {
  if (file.empty()) return ScenarioDocument::FromText("", "(embedded paper scenario)");
  return ScenarioDocument::FromFile(file);
}

std::vector<ScenarioOverride> ParseSetArguments(const std::vector<std::string>& sets) {
  std::vector<ScenarioOverride> overrides;
  for (const std::string& text : sets) {
    if (text.find('=') == std::string::npos) {
      throw std::invalid_argument("--set '" + text + "'. Violated constraint: KEY=VALUE.");
    }
    SweepAxis axis;
    try {
      axis = SweepAxis::Parse(text);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("--set ") + e.what());
    }
    if (axis.n != 1) throw std::invalid_argument("--set '" + text + "'. Violated constraint: a single VALUE (ranges belong to `hytrack sweep`).");
    overrides.push_back({axis.key, axis.lo});
  }
  return overrides;
}

bool GateTheoremTwo(const Scenario& scenario, bool allow_unverified, const std::string& command,
                    std::ostream& err) {
  bool ok = true;
  for (const ControllerSpec& c : scenario.controllers) {
    const auto law = ControllerRegistry::BuiltIn().Create(c.name, c.gains);
    if (!law->RequiresTheoremTwo()) continue;
    const LmiReport report = CheckTheoremTwo(c.gains.P, c.gains.kp, c.gains.kd);
    if (report.Holds()) continue;
    std::ostringstream why;
    if (!report.p_symmetric) why << "P is not symmetric";
    else if (!report.p_positive_definite) why << "P is not positive definite (min eigenvalue " << report.p_min_eigenvalue << ")";
    else why << "the LMI (13) PA + AᵀP ≺ 0 is violated (max eigenvalue " << report.lmi_max_eigenvalue << " >= 0)";
    err << "hytrack " << command << ": " << (allow_unverified ? "warning" : "error")
        << ": controller '" << c.name << "' (k_p = " << c.gains.kp << ", k_d = " << c.gains.kd
        << "): " << why.str() << ", so Theorem 2 does not guarantee tracking"
        << (allow_unverified ? "; running anyway (--allow-unverified)"
                             : ". Fix P (e.g. P: synthesize) or pass --allow-unverified")
        << "\n";
    ok = false;
  }
  return ok || allow_unverified;
}

}  // namespace hytrack::app
