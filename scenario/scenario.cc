#include "hytrack/scenario/scenario.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "hytrack/controllers/dissipative_tracking_law.h"
#include "hytrack/models/paper_example.h"
#include "hytrack/models/validation.h"

namespace hytrack {

std::shared_ptr<const TrackingLaw> MakeLaw(const ControllerSpec& spec, const LawSetup& setup) {
  if (spec.factory) return spec.factory(spec, setup);
  if (spec.expression) {
    return std::make_shared<ExpressionLaw>(spec.expression, spec.gains, setup.model->num_dofs(),
                                           setup.model->num_inputs());
  }
  if (spec.name == kNoLaw) return nullptr;
  return ControllerRegistry::BuiltIn().Create(spec.name, setup);
}

std::optional<TheoremTwoReport> TheoremTwoConditions(const Scenario& scenario, const ControllerSpec& spec) {
  const std::shared_ptr<const TrackingLaw> law = MakeLaw(spec, scenario.SetupFor(spec));
  const auto* switching = dynamic_cast<const DissipativeTrackingLaw*>(law.get());
  if (law == nullptr || !law->RequiresTheoremTwo() || switching == nullptr) return std::nullopt;
  return CheckTheoremTwo(*switching, *scenario.model);
}

Scenario Scenario::Paper() {
  const PaperExample ex;
  Scenario s;
  s.name = "paper";
  s.source = "(embedded paper scenario)";
  s.model_type = "plant";
  s.model = ex.MakePlant();
  s.reference = ex.MakeTrackedReference();
  s.reference_source = ReferenceSource::kIntegrated;
  s.r_q0 = Eigen::VectorXd::Constant(1, ex.ReferenceStart()(0));
  s.r_v0 = Eigen::VectorXd::Constant(1, ex.ReferenceStart()(1));
  s.q_impact = Eigen::VectorXd::Zero(1);
  s.q0 = ex.q0();
  s.v0 = ex.v0();
  s.t_end = ex.t_end;
  s.solver.output_dt = 0.01;
  for (const std::string& name : s.DefaultControllerNames()) {
    ControllerSpec spec;
    spec.name = name;
    spec.gains = ex.MatchedGains();
    s.controllers.push_back(spec);
  }
  s.evaluation_P = ex.gains.P;
  s.bouncing_ball = ex.ball;
  return s;
}

std::vector<std::string> Scenario::DefaultControllerNames() const {
  if (!reference) return {kNoLaw};
  if (model_type == "plant") return {"pd", "ideal", "dissipative"};
  return {"pd"};
}

LawSetup Scenario::SetupFor(const ControllerSpec& spec) const {
  LawSetup setup;
  setup.model = model;
  setup.gains = spec.gains;
  setup.q_impact = q_impact.size() == num_dofs() ? q_impact : Eigen::VectorXd::Zero(num_dofs());
  setup.spreading = spec.spreading;
  return setup;
}

HybridProblem Scenario::MakeProblem(const ControllerSpec& controller) const {
  HybridProblem p;
  p.model = model;
  p.reference = reference;
  p.reference_source = reference_source;
  p.r_q0 = r_q0;
  p.r_v0 = r_v0;
  p.law = MakeLaw(controller, SetupFor(controller));
  p.q0 = q0;
  p.v0 = v0;
  p.t0 = t0;
  p.t_end = t_end;
  p.contact_stabilization = contact_stabilization;
  p.implementation = controller.implementation;
  ThrowIfInvalid(p);
  return p;
}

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

double Scenario::UltimateWindow() const {
  const double horizon = t_end - t0;
  if (bouncing_ball) return std::min(bouncing_ball->Period(), horizon);
  if (generated) return std::min(generated->options().period, horizon);
  return 0.1 * horizon;
}

TrackingYardstick Scenario::Yardstick() const {
  if (!reference) return TrackingYardstick();
  return TrackingYardstick::For(model, SetupFor(ControllerSpec()).q_impact, evaluation_P);
}

bool Scenario::IsValid(std::string* error) const {
  if (!solver.IsValid(error)) return false;
  if (!model) return Violation("Scenario", "model", "null", "a model", error);
  if (controllers.empty()) return Violation("Scenario", "controllers", "[]", "at least one law (or none)", error);
  const ControllerRegistry& registry = ControllerRegistry::BuiltIn();
  const int n = num_dofs();
  for (const ControllerSpec& c : controllers) {
    if (!c.expression && !c.factory && c.name != kNoLaw &&
        !registry.CheckName(c.name, "Scenario", "controllers.name", error)) {
      return false;
    }
    if (c.name != kNoLaw && !c.gains.IsValid(error)) return false;
    if (c.name != kNoLaw && c.gains.dofs() != n) {
      return Violation("Scenario", "gains.kp", FormatMatrix(c.gains.kp),
                       "n x n for the model's n = " + std::to_string(n), error);
    }
    if (!c.implementation.IsValid(n, model->num_inputs(), error)) return false;
  }
  for (const ControllerSpec& c : controllers) {
    HybridProblem p;
    try {
      p = MakeProblem(c);
    } catch (const std::invalid_argument& e) {
      if (error != nullptr) *error = e.what();
      return false;
    }
    if (!CheckMethodApplies(p, solver.method, "SimulatorOptions", "method", error)) return false;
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
