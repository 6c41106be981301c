// The paper's example (Section V) through hytrack's public API: run the dissipative law (12) and
// print d_eps at the end.

#include <cstdio>

#include <hytrack/controllers/dissipative_tracking_controller.h>
#include <hytrack/controllers/error_measures.h>
#include <hytrack/models/paper_example.h>
#include <hytrack/solver/hybrid_simulator.h>

int main() {
  const hytrack::PaperExample example;  // G = 10, eps = 1/2, v = 5, x(0) = (2, 10)
  hytrack::HybridProblem problem;
  problem.plant = example.MakePlant();
  problem.feedforward = example.MakeFeedforward();  // (14)
  problem.controller =
      std::make_shared<hytrack::DissipativeTrackingController>(example.MatchedGains());
  problem.r0 = example.ReferenceStart();  // (0, v)
  problem.x0 = example.x0;
  problem.t_end = 30.0;

  const hytrack::SimulationResult result = hytrack::HybridSimulator().Simulate(problem);
  const hytrack::ArcSample& end = result.arc.samples.back();
  std::printf("%s\nd_eps(t = %g) = %.3e\n", result.BriefReport().c_str(), end.t,
              hytrack::DissipativeDistance(end.r, end.x, example.ball.restitution));
  return result.ReachedEnd() ? 0 : 1;
}
