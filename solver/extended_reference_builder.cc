#include "hytrack/solver/extended_reference_builder.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "hytrack/controllers/pd_controller.h"
#include "hytrack/models/validation.h"
#include "hytrack/solver/hybrid_simulator.h"

namespace hytrack {
namespace {

struct ImpactStates {
  double time = 0.0;
  State pre = State::Zero();
  State post = State::Zero();
};

// RK4 substeps per node interval (between breakpoints of the force).
constexpr int kSubsteps = 8;

double Probe(double t) { return 1e-6 * std::max(1.0, std::abs(t)); }

int PieceAt(const Force& force, double s) { return force.Piece(s, force.NextBreakpoint(s)); }

// The flow ṙ = (r2, f(t, r) + u_ff) of one extension: the force's pieces follow t, the
// feedforward's piece is the extension's own.
class ExtensionFlow {
 public:
  ExtensionFlow(const Force& force, const Force* feedforward, int feedforward_piece)
      : force_(force), feedforward_(feedforward), feedforward_piece_(feedforward_piece) {}

  double Acceleration(double t, const State& r, int force_piece) const {
    const double u_ff =
        feedforward_ != nullptr ? feedforward_->Value(t, 0.0, 0.0, feedforward_piece_) : 0.0;
    return force_.Value(t, r(0), r(1), force_piece) + u_ff;
  }
  double Acceleration(double t, const State& r) const {
    return Acceleration(t, r, PieceAt(force_, t));
  }

  // From (t_a, r) to t_b (either direction), RK4, split at the force's breakpoints in between.
  State Advance(double t_a, State r, double t_b) const {
    const double lo = std::min(t_a, t_b), hi = std::max(t_a, t_b);
    std::vector<double> cuts{lo};
    for (double b = force_.NextBreakpoint(lo); b < hi; b = force_.NextBreakpoint(b)) cuts.push_back(b);
    cuts.push_back(hi);
    if (t_b < t_a) std::reverse(cuts.begin(), cuts.end());
    for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
      const double a = cuts[i], b = cuts[i + 1];
      const int piece = force_.Piece(std::min(a, b), std::max(a, b));
      const double h = (b - a) / kSubsteps;
      for (int s = 0; s < kSubsteps; ++s) {
        const double t = a + s * h;
        auto field = [&](double tt, const State& q) {
          return State(q(1), Acceleration(tt, q, piece));
        };
        const State k1 = field(t, r);
        const State k2 = field(t + 0.5 * h, r + 0.5 * h * k1);
        const State k3 = field(t + 0.5 * h, r + 0.5 * h * k2);
        const State k4 = field(t + h, r + h * k3);
        r += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
      }
    }
    return r;
  }

 private:
  const Force& force_;
  const Force* feedforward_;
  int feedforward_piece_;
};

ExtendedReference::Node MakeNode(double t, const State& r, double acceleration) {
  ExtendedReference::Node n;
  n.t = t;
  n.position = r(0);
  n.velocity = r(1);
  n.acceleration = acceleration;
  return n;
}

// The impacts of the reference integrated under u_ff over [t0, t_end]: the simulator's own run
// of (6) with the plant started on the reference (the PD then applies u = u_ff).
std::vector<ImpactStates> IntegratedImpacts(const HybridProblem& problem,
                                            const SimulatorOptions& options, double t_end) {
  HybridProblem reference = problem;
  reference.reference_source = ReferenceSource::kIntegrated;
  if (problem.reference_source == ReferenceSource::kClosedForm) {
    const ReferenceTrajectory& cf = *problem.closed_form_reference;
    reference.r0 = cf.Evaluate(problem.t0, cf.IntervalAt(problem.t0));
  }
  reference.x0 = reference.r0;
  reference.t_end = t_end;
  reference.implementation = ImplementationOptions();
  reference.extended_reference = nullptr;
  reference.controller = std::make_shared<PdController>(ControllerGains());
  SimulatorOptions quiet = options;
  quiet.output_dt = 0.0;
  if (quiet.method == IntegrationMethod::kAffine) quiet.method = IntegrationMethod::kAdams;
  const SimulationResult result = HybridSimulator(quiet).Simulate(reference);
  std::vector<ImpactStates> impacts;
  for (const HybridEvent& e : result.arc.events) {
    if (e.kind != EventKind::kImpact) continue;
    if (e.copy != EventCopy::kReference && e.copy != EventCopy::kBoth) continue;
    impacts.push_back({e.t, State(e.pre(0), e.pre(1)), State(e.post(0), e.post(1))});
  }
  return impacts;
}

}  // namespace

std::shared_ptr<const ExtendedReference> BuildExtendedReference(const HybridProblem& problem,
                                                                const SimulatorOptions& options,
                                                                const ExtensionRequest& request) {
  ThrowIfInvalid(request);
  const ReferenceTrajectory* cf = problem.closed_form_reference.get();
  ExtensionSource source = request.source;
  if (source == ExtensionSource::kAuto) {
    source = problem.reference_source == ReferenceSource::kClosedForm ? ExtensionSource::kAnalytic
                                                                      : ExtensionSource::kIntegrated;
  }
  if (source == ExtensionSource::kAnalytic && cf == nullptr) {
    throw std::invalid_argument(
        "extension = analytic. Violated constraint: the scenario's reference has a closed form "
        "(reference.closed_form)");
  }
  // The impacts up to t_end plus one horizon more, so that Δ, found from them, is covered.
  const double span = problem.t_end - problem.t0;
  const double horizon = problem.t_end + span;
  std::vector<ImpactStates> impacts;
  const int offset = cf != nullptr ? cf->IntervalAt(problem.t0) : 0;
  if (source == ExtensionSource::kAnalytic) {
    for (int k = 0;; ++k) {
      const double tk = cf->ImpactTime(offset + k);
      if (!(tk <= horizon)) break;
      impacts.push_back({tk, cf->Evaluate(tk, offset + k), cf->Evaluate(tk, offset + k + 1)});
    }
  } else {
    impacts = IntegratedImpacts(problem, options, horizon);
  }
  double shortest = impacts.empty() ? span : impacts.front().time - problem.t0;
  if (impacts.size() >= 2) {
    shortest = impacts[1].time - impacts[0].time;
    for (std::size_t k = 2; k < impacts.size(); ++k) {
      shortest = std::min(shortest, impacts[k].time - impacts[k - 1].time);
    }
  }
  double window = request.window > 0.0 ? request.window : request.window_fraction * shortest;
  if (!(window > 0.0)) window = request.window_fraction * span;
  while (!impacts.empty() && impacts.back().time > problem.t_end + window) impacts.pop_back();

  const Force& force = problem.plant->force();
  const Force* ff = problem.feedforward.get();
  const int n = request.nodes;
  std::vector<ExtendedReference::Impact> table;
  table.reserve(impacts.size());
  for (std::size_t k = 0; k < impacts.size(); ++k) {
    const ImpactStates& impact = impacts[k];
    const double tk = impact.time;
    const ExtensionFlow ante(force, ff, ff != nullptr ? PieceAt(*ff, tk - Probe(tk)) : 0);
    const ExtensionFlow post(force, ff, ff != nullptr ? PieceAt(*ff, tk + Probe(tk)) : 0);
    ExtendedReference::Impact out;
    out.time = tk;
    out.ante.resize(n);
    out.post.resize(n);
    State r_ante = impact.pre, r_post = impact.post;
    for (int i = 0; i < n; ++i) {
      const double t_ante = tk + window * i / (n - 1);
      const double t_post = tk - window * (n - 1 - i) / (n - 1);  // filled from the end
      const double t_back = tk - window * i / (n - 1);
      if (source == ExtensionSource::kAnalytic) {
        const State a = cf->Evaluate(t_ante, offset + static_cast<int>(k));
        const State p = cf->Evaluate(t_post, offset + static_cast<int>(k) + 1);
        out.ante[i] = MakeNode(t_ante, a, ante.Acceleration(t_ante, a));
        out.post[i] = MakeNode(t_post, p, post.Acceleration(t_post, p));
      } else {
        if (i > 0) {
          r_ante = ante.Advance(tk + window * (i - 1) / (n - 1), r_ante, t_ante);
          r_post = post.Advance(tk - window * (i - 1) / (n - 1), r_post, t_back);
        }
        out.ante[i] = MakeNode(t_ante, r_ante, ante.Acceleration(t_ante, r_ante));
        out.post[n - 1 - i] = MakeNode(t_back, r_post, post.Acceleration(t_back, r_post));
      }
    }
    table.push_back(std::move(out));
  }
  std::ostringstream describe;
  describe << ToString(source) << " extensions of " << table.size()
           << " reference impacts, window " << FormatShortest(window) << " s";
  return std::make_shared<ExtendedReference>(window, std::move(table), describe.str());
}

}  // namespace hytrack
