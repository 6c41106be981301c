// The paper's example (Section V) through hytrack's public API: run the dissipative law (12) and
// print d_eps at the end.

#include <cstdio>

#include <hytrack/controllers/controller_registry.h>
#include <hytrack/controllers/error_measures.h>
#include <hytrack/models/paper_example.h>
#include <hytrack/solver/simulator.h>

int main() {
  const hytrack::PaperExample example;  // G = 10, eps = 1/2, v = 5, x(0) = (2, 10)
  hytrack::HybridProblem problem;
  problem.model = example.MakePlant();                // (1): f = -G
  problem.reference = example.MakeTrackedReference();  // (15) under its feedforward (14)
  problem.r_q0 = Eigen::VectorXd::Constant(1, example.ReferenceStart()(0));  // r(0) = (0, v)
  problem.r_v0 = Eigen::VectorXd::Constant(1, example.ReferenceStart()(1));
  problem.law = hytrack::ControllerRegistry::BuiltIn().Create(
      "dissipative", hytrack::LawSetup::OneDof(problem.model, example.MatchedGains()));  // (12)
  problem.q0 = example.q0();
  problem.v0 = example.v0();
  problem.t_end = 30.0;

  const hytrack::SimulationResult result = hytrack::Simulator().Simulate(problem);
  const hytrack::ArcSample& end = result.arc.samples.back();
  const hytrack::State r(end.r_q(0), end.r_v(0)), x(end.q(0), end.v(0));
  std::printf("%s\nd_eps(t = %g) = %.3e\n", result.BriefReport().c_str(), end.t,
              hytrack::DissipativeDistance(r, x, example.ball.restitution));
  return result.ReachedEnd() ? 0 : 1;
}
