#include "hytrack/scenario/scenario.h"

#include <algorithm>
#include <cmath>

#include "hytrack/controllers/controller_registry.h"
#include "hytrack/models/paper_example.h"
#include "hytrack/models/validation.h"

#include <utility>

namespace hytrack {

std::optional<LmiReport> TheoremTwoConditions(const ControllerSpec& spec) {
  if (!MakeController(spec)->RequiresTheoremTwo()) {
    return std::nullopt;
  }
  return CheckTheoremTwo(spec.gains.P, spec.gains.kp, spec.gains.kd);
}

Scenario Scenario::Paper() {
  const PaperExample ex;
  Scenario s;
  s.name = "paper";
  s.plant = ex.MakePlant();
  s.feedforward = ex.MakeFeedforward();
  s.closed_form_reference = ex.MakeReference();
  s.reference_source = ReferenceSource::kIntegrated;
  s.r0 = ex.ReferenceStart();
  s.x0 = ex.x0;
  s.t_end = ex.t_end;
  s.solver.output_dt = 0.01;
  for (const std::string& name : DefaultControllerNames()) {
    ControllerSpec spec;
    spec.name = name;
    spec.gains = ex.MatchedGains();
    s.controllers.push_back(spec);
  }
  s.evaluation_P = ex.gains.P;
  s.bouncing_ball = ex.ball;
  return s;
}

HybridProblem Scenario::Assemble(const ControllerSpec& spec) const {
  HybridProblem p;
  p.implementation = spec.implementation;
  p.plant = plant;
  p.feedforward = feedforward;
  p.closed_form_reference = closed_form_reference;
  p.controller = MakeController(spec);
  p.reference_source = reference_source;
  p.r0 = r0;
  p.x0 = x0;
  p.t0 = t0;
  p.t_end = t_end;
  return p;
}

HybridProblem Scenario::MakeProblem(const ControllerSpec& controller) const {
  HybridProblem p = Assemble(controller);
  ThrowIfInvalid(p);
  return p;
}

std::shared_ptr<const TrackingController> MakeController(const ControllerSpec& spec) {
  if (spec.factory) return spec.factory(spec);
  if (spec.expression) return std::make_shared<ExpressionLaw>(spec.expression, spec.gains);
  if (IsReferenceSpreadingName(spec.name)) {
    return std::make_shared<ReferenceSpreadingLaw>(
        spec.gains, spec.spreading.value_or(ReferenceSpreadingPreset(spec.name)), spec.name);
  }
  return ControllerRegistry::BuiltIn().Create(spec.name, spec.gains);
}

double Scenario::UltimateWindow() const {
  const double horizon = t_end - t0;
  if (bouncing_ball) return std::min(bouncing_ball->Period(), horizon);
  return 0.1 * horizon;
}

std::vector<std::string> Scenario::DefaultControllerNames() { return {"pd", "ideal", "dissipative"}; }

ControllerSpec Scenario::SpecFor(const std::string& name) const {
  for (const ControllerSpec& c : controllers) {
    if (c.name == name) return c;
  }
  ControllerSpec spec;
  spec.name = name;
  if (!controllers.empty()) {
    spec.gains = controllers.front().gains;
    spec.implementation = controllers.front().implementation;
  }
  return spec;
}

void Scenario::SelectControllers(const std::vector<std::string>& names) {
  std::vector<ControllerSpec> chosen;
  for (const std::string& name : names) chosen.push_back(SpecFor(name));
  controllers = std::move(chosen);
}

bool Scenario::IsValid(std::string* error) const {
  if (!solver.IsValid(error)) return false;
  if (controllers.empty()) {
    return Violation("Scenario", "controllers", "[]", "at least one controller", error);
  }
  const ControllerRegistry& registry = ControllerRegistry::BuiltIn();
  for (const ControllerSpec& c : controllers) {
    if (!c.expression && !c.factory && !registry.CheckName(c.name, "Scenario", "controllers.name", error)) {
      return false;
    }
    if (!c.gains.IsValid(error)) return false;
    if (!c.implementation.IsValid(error)) return false;
  }
  const ControllerSpec& first = controllers.front();
  if (!Assemble(first).IsValid(error)) return false;
  for (const ControllerSpec& c : controllers) {
    if (!CheckMethodApplies(Assemble(c), solver.method, "Scenario", "solver.method", error)) {
      return false;
    }
  }
  return true;
}

double EstimatedGridRows(const Scenario& scenario) {
  const double dt = scenario.solver.output_dt;
  return dt > 0.0 ? std::floor((scenario.t_end - scenario.t0) / dt) + 1.0 : 0.0;
}

bool CheckGridSize(const Scenario& scenario, double limit, std::string* error) {
  const double rows = EstimatedGridRows(scenario);
  if (rows <= limit) return true;
  return Violation("Scenario", "t_end", FormatShortest(scenario.t_end),
                   "the output grid (--t-end / solver.output_dt = " + FormatShortest(scenario.solver.output_dt) +
                       ") stays within " + FormatShortest(limit) + " rows per run; this run would record " +
                       FormatShortest(rows) + ": use a larger --dt, or --dt 0 for no grid (only the jump rows)",
                   error);
}

}  // namespace hytrack
