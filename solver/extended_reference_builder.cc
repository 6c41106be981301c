#include "hytrack/solver/extended_reference_builder.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <Eigen/Cholesky>

#include "hytrack/controllers/computed_torque_pd.h"
#include "hytrack/models/validation.h"
#include "hytrack/solver/simulator.h"

namespace hytrack {
namespace {

using Eigen::VectorXd;

struct ImpactStates {
  double time = 0.0;
  VectorXd pre_q, pre_v, post_q, post_v;
};

// RK4 substeps per node interval (between breakpoints of the model).
constexpr int kSubsteps = 8;

double Probe(double t) { return 1e-6 * std::max(1.0, std::abs(t)); }

// The flow q̈ = M(q)⁻¹(u_ff − h(t, q, v)) of one extension: the model's pieces follow t, the
// feedforward's piece is the extension's own.
class ExtensionFlow {
 public:
  ExtensionFlow(const MechanicalModel& model, const Reference& reference, int feedforward_piece)
      : model_(model), reference_(reference), feedforward_piece_(feedforward_piece) {}

  VectorXd Acceleration(double t, const VectorXd& q, const VectorXd& v, int model_piece) const {
    VectorXd u, h;
    Eigen::MatrixXd M;
    reference_.CalcFeedforward(t, feedforward_piece_, &u);
    model_.CalcBiasTermOnPiece(t, q, v, model_piece, &h);
    model_.CalcMassMatrix(q, &M);
    return M.llt().solve(u - h);
  }
  VectorXd Acceleration(double t, const VectorXd& q, const VectorXd& v) const {
    return Acceleration(t, q, v, model_.Piece(t, model_.NextBreakpoint(t)));
  }

  // From (t_a, q, v) to t_b (either direction), RK4, split at the model's breakpoints between.
  void Advance(double t_a, VectorXd* q, VectorXd* v, double t_b) const {
    const double lo = std::min(t_a, t_b), hi = std::max(t_a, t_b);
    std::vector<double> cuts{lo};
    for (double b = model_.NextBreakpoint(lo); b < hi; b = model_.NextBreakpoint(b)) cuts.push_back(b);
    cuts.push_back(hi);
    if (t_b < t_a) std::reverse(cuts.begin(), cuts.end());
    const Eigen::Index n = q->size();
    VectorXd y(2 * n);
    y << *q, *v;
    for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
      const double a = cuts[i], b = cuts[i + 1];
      const int piece = model_.Piece(std::min(a, b), std::max(a, b));
      const double h = (b - a) / kSubsteps;
      auto field = [&](double tt, const VectorXd& z) {
        VectorXd dz(2 * n);
        dz << z.tail(n), Acceleration(tt, z.head(n), z.tail(n), piece);
        return dz;
      };
      for (int s = 0; s < kSubsteps; ++s) {
        const double t = a + s * h;
        const VectorXd k1 = field(t, y);
        const VectorXd k2 = field(t + 0.5 * h, y + 0.5 * h * k1);
        const VectorXd k3 = field(t + 0.5 * h, y + 0.5 * h * k2);
        const VectorXd k4 = field(t + h, y + h * k3);
        y += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
      }
    }
    *q = y.head(n);
    *v = y.tail(n);
  }

 private:
  const MechanicalModel& model_;
  const Reference& reference_;
  int feedforward_piece_;
};

// One extension from t_k over `span` (> 0: the ante-impact one forwards from the pre-impact
// state; < 0: the post-impact one backwards from the post-impact state) at `count` equally
// spaced nodes, returned in increasing t. With `flight` the nodes are its values (and its
// acceleration, or the flow's when the reference takes it from the model), else the flow's.
std::vector<ExtendedReference::Node> Tabulate(const ExtensionFlow& flow, VectorXd q, VectorXd v, double tk, double span,
                                              int count, const std::function<void(double, ExtendedReference::Node*)>& flight) {
  std::vector<ExtendedReference::Node> nodes(static_cast<std::size_t>(count));
  double t_previous = tk;
  for (int i = 0; i < count; ++i) {
    const double t = tk + span * i / (count - 1);
    ExtendedReference::Node& node = nodes[static_cast<std::size_t>(i)];
    node.t = t;
    if (flight) {
      flight(t, &node);
      if (node.a.size() == 0) node.a = flow.Acceleration(t, node.q, node.v);
    } else {
      if (i > 0) flow.Advance(t_previous, &q, &v, t);
      node.q = q;
      node.v = v;
      node.a = flow.Acceleration(t, q, v);
    }
    t_previous = t;
  }
  if (span < 0.0) std::reverse(nodes.begin(), nodes.end());
  return nodes;
}

// The impacts of the reference integrated under u_ff over [t0, t_end]: the simulator's own run
// of (6) with the plant started on the reference (the computed-torque PD then applies u = u_ff).
std::vector<ImpactStates> IntegratedImpacts(const HybridProblem& problem, const SimulatorOptions& options, double t_end) {
  HybridProblem reference = problem;
  reference.reference_source = ReferenceSource::kIntegrated;
  if (reference.r_q0.size() == 0) problem.reference->Evaluate(problem.t0, &reference.r_q0, &reference.r_v0);
  reference.q0 = reference.r_q0;
  reference.v0 = reference.r_v0;
  reference.t_end = t_end;
  reference.implementation = ImplementationOptions();
  reference.extended_reference = nullptr;
  const int n = problem.model->num_dofs();
  reference.law = std::make_shared<ComputedTorquePd>(Eigen::MatrixXd::Identity(n, n), Eigen::MatrixXd::Identity(n, n));
  SimulatorOptions quiet = options;
  quiet.output_dt = 0.0;
  if (quiet.method == IntegrationMethod::kAffine) quiet.method = IntegrationMethod::kAdams;
  const SimulationResult result = Simulator(quiet).Simulate(reference);
  std::vector<ImpactStates> impacts;
  for (const HybridEvent& e : result.arc.events) {
    if (e.kind != EventKind::kImpact) continue;
    if (e.copy != EventCopy::kReference && e.copy != EventCopy::kBoth) continue;
    impacts.push_back({e.t, e.pre.r_q, e.pre.r_v, e.post.r_q, e.post.r_v});
  }
  return impacts;
}

}  // namespace

std::shared_ptr<const ExtendedReference> BuildExtendedReference(const HybridProblem& problem,
                                                                const SimulatorOptions& options,
                                                                const ExtensionRequest& request) {
  ThrowIfInvalid(request);
  if (!problem.reference) {
    throw std::invalid_argument("extended references: HybridProblem::reference = null. Violated constraint: a reference.");
  }
  const Reference& ref = *problem.reference;
  ExtensionSource source = request.source;
  if (source == ExtensionSource::kAuto) {
    source = problem.reference_source == ReferenceSource::kClosedForm ? ExtensionSource::kAnalytic : ExtensionSource::kIntegrated;
  }
  if (source == ExtensionSource::kAnalytic && !ref.HasClosedForm()) {
    throw std::invalid_argument(
        "extension = analytic. Violated constraint: the scenario's reference has a closed form (reference.closed_form)");
  }
  // The impacts up to t_end + Δ, Δ at most request.window or window_fraction × the span.
  const double span = problem.t_end - problem.t0;
  const double horizon = problem.t_end + (request.window > 0.0 ? request.window : request.window_fraction * span);
  std::vector<ImpactStates> impacts;
  const long offset = ref.HasClosedForm() ? ref.FlightAt(problem.t0) : 0;
  if (source == ExtensionSource::kAnalytic) {
    for (long k = 0;; ++k) {
      const double tk = ref.ImpactTime(offset + k);
      if (!(tk <= horizon)) break;
      ImpactStates s;
      s.time = tk;
      VectorXd a;
      ref.EvaluateOnFlight(tk, offset + k, ref.Piece(tk - Probe(tk), tk), &s.pre_q, &s.pre_v, nullptr);
      ref.EvaluateOnFlight(tk, offset + k + 1, ref.Piece(tk, tk + Probe(tk)), &s.post_q, &s.post_v, nullptr);
      impacts.push_back(std::move(s));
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

  const MechanicalModel& model = *problem.model;
  const bool model_acceleration = ref.AccelerationFromTheModel();
  std::vector<ExtendedReference::Impact> table;
  table.reserve(impacts.size());
  for (std::size_t k = 0; k < impacts.size(); ++k) {
    const ImpactStates& impact = impacts[k];
    const double tk = impact.time;
    const int ante_piece = ref.Piece(tk - Probe(tk), tk), post_piece = ref.Piece(tk, tk + Probe(tk));
    const ExtensionFlow ante(model, ref, ante_piece);
    const ExtensionFlow post(model, ref, post_piece);
    std::function<void(double, ExtendedReference::Node*)> ante_flight, post_flight;  // flights k and k + 1
    if (source == ExtensionSource::kAnalytic) {
      const long j = offset + static_cast<long>(k);
      ante_flight = [&ref, j, ante_piece, model_acceleration](double t, ExtendedReference::Node* node) {
        ref.EvaluateOnFlight(t, j, ante_piece, &node->q, &node->v, model_acceleration ? nullptr : &node->a);
      };
      post_flight = [&ref, j, post_piece, model_acceleration](double t, ExtendedReference::Node* node) {
        ref.EvaluateOnFlight(t, j + 1, post_piece, &node->q, &node->v, model_acceleration ? nullptr : &node->a);
      };
    }
    ExtendedReference::Impact out;
    out.time = tk;
    out.ante = Tabulate(ante, impact.pre_q, impact.pre_v, tk, window, request.nodes, ante_flight);
    out.post = Tabulate(post, impact.post_q, impact.post_v, tk, -window, request.nodes, post_flight);
    table.push_back(std::move(out));
  }
  std::ostringstream describe;
  describe << ToString(source) << " extensions of " << table.size() << " reference impacts, window "
           << FormatShortest(window) << " s";
  return std::make_shared<ExtendedReference>(window, std::move(table), describe.str());
}

}  // namespace hytrack
