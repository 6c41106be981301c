#include "hytrack/solver/extended_reference_builder.h"

#include <algorithm>
#include <cmath>
#include <functional>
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

// One extension from t_k over `span` (> 0: the ante-impact one forwards from the pre-impact
// state; < 0: the post-impact one backwards from the post-impact state) at n equally spaced
// nodes, returned in increasing t. With `closed_form` the nodes are its values, else the flow's.
std::vector<ExtendedReference::Node> Tabulate(const ExtensionFlow& flow, State r, double tk, double span, int n,
                                              const std::function<State(double)>& closed_form) {
  std::vector<ExtendedReference::Node> nodes(static_cast<std::size_t>(n));
  double t_previous = tk;
  for (int i = 0; i < n; ++i) {
    const double t = tk + span * i / (n - 1);
    if (closed_form) {
      r = closed_form(t);
    } else if (i > 0) {
      r = flow.Advance(t_previous, r, t);
    }
    ExtendedReference::Node& node = nodes[static_cast<std::size_t>(i)];
    node.t = t;
    node.position = r(0);
    node.velocity = r(1);
    node.acceleration = flow.Acceleration(t, r);
    t_previous = t;
  }
  if (span < 0.0) std::reverse(nodes.begin(), nodes.end());
  return nodes;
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
  // The impacts up to t_end + Δ, Δ at most request.window or window_fraction × the span.
  const double span = problem.t_end - problem.t0;
  const double horizon = problem.t_end + (request.window > 0.0 ? request.window : request.window_fraction * span);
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
  // The shortest interval between consecutive impacts in [t0, t_end]; with fewer than two there,
  // from t0 to the first one, or the span: so Δ ≤ window_fraction × span, which `horizon` covers.
  double shortest = span;
  if (!impacts.empty() && impacts.front().time <= problem.t_end) shortest = impacts.front().time - problem.t0;
  bool pair = false;
  for (std::size_t k = 1; k < impacts.size() && impacts[k].time <= problem.t_end; ++k) {
    const double interval = impacts[k].time - impacts[k - 1].time;
    shortest = pair ? std::min(shortest, interval) : interval;
    pair = true;
  }
  double window = request.window > 0.0 ? request.window : request.window_fraction * shortest;
  if (!(window > 0.0)) window = request.window_fraction * span;
  while (!impacts.empty() && impacts.back().time > problem.t_end + window) impacts.pop_back();

  const Force& force = problem.plant->force();
  const Force* ff = problem.feedforward.get();
  std::vector<ExtendedReference::Impact> table;
  table.reserve(impacts.size());
  for (std::size_t k = 0; k < impacts.size(); ++k) {
    const ImpactStates& impact = impacts[k];
    const double tk = impact.time;
    const ExtensionFlow ante(force, ff, ff != nullptr ? PieceAt(*ff, tk - Probe(tk)) : 0);
    const ExtensionFlow post(force, ff, ff != nullptr ? PieceAt(*ff, tk + Probe(tk)) : 0);
    std::function<State(double)> ante_flight, post_flight;  // the closed form's flights k and k + 1
    if (source == ExtensionSource::kAnalytic) {
      const int j = offset + static_cast<int>(k);
      ante_flight = [cf, j](double t) { return cf->Evaluate(t, j); };
      post_flight = [cf, j](double t) { return cf->Evaluate(t, j + 1); };
    }
    ExtendedReference::Impact out;
    out.time = tk;
    out.ante = Tabulate(ante, impact.pre, tk, window, request.nodes, ante_flight);
    out.post = Tabulate(post, impact.post, tk, -window, request.nodes, post_flight);
    table.push_back(std::move(out));
  }
  std::ostringstream describe;
  describe << ToString(source) << " extensions of " << table.size()
           << " reference impacts, window " << FormatShortest(window) << " s";
  return std::make_shared<ExtendedReference>(window, std::move(table), describe.str());
}

}  // namespace hytrack
