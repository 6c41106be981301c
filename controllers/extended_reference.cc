#include "hytrack/controllers/extended_reference.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "hytrack/models/validation.h"

namespace hytrack {

std::string ToString(ExtensionSource source) {
  switch (source) {
    case ExtensionSource::kIntegrated:
      return "integrated";
    case ExtensionSource::kAnalytic:
      return "analytic";
    default:
      return "auto";
  }
}

ExtensionSource ParseExtensionSource(const std::string& text) {
  if (text == "auto") return ExtensionSource::kAuto;
  if (text == "integrated") return ExtensionSource::kIntegrated;
  if (text == "analytic") return ExtensionSource::kAnalytic;
  throw std::invalid_argument("extension = '" + text +
                              "'. Violated constraint: one of auto, integrated, analytic.");
}

bool ExtensionRequest::IsValid(std::string* error) const {
  if (!CheckNonNegative("ExtensionRequest", "window", window, error)) return false;
  if (!CheckInHalfOpen("ExtensionRequest", "window_fraction", window_fraction, 0.0, 0.5, error)) {
    return false;  // the windows [t_k - Δ, t_k + Δ] of consecutive impacts never overlap
  }
  if (nodes < 2) return Violation("ExtensionRequest", "nodes", std::to_string(nodes), ">= 2", error);
  return true;
}

ExtendedReference::ExtendedReference(double window, std::vector<Impact> impacts,
                                     std::string source)
    : window_(window), impacts_(std::move(impacts)), source_(std::move(source)) {
  if (!(window_ > 0.0) || !std::isfinite(window_)) {
    throw std::invalid_argument("ExtendedReference: the window must be positive and finite");
  }
  for (const Impact& impact : impacts_) {
    for (const std::vector<Node>* nodes : {&impact.ante, &impact.post}) {
      if (nodes->size() < 2) throw std::invalid_argument("ExtendedReference: fewer than 2 nodes");
      for (std::size_t i = 1; i < nodes->size(); ++i) {
        if (!((*nodes)[i].t > (*nodes)[i - 1].t)) {
          throw std::invalid_argument("ExtendedReference: nodes out of order");
        }
      }
      for (const Node& node : *nodes) {
        const Eigen::Index n = nodes->front().q.size();
        if (n == 0 || node.q.size() != n || node.v.size() != n || node.a.size() != n) {
          throw std::invalid_argument("ExtendedReference: nodes of different sizes");
        }
      }
    }
  }
}

// The quintic Hermite interpolant of (position, velocity, acceleration) at the two ends of the
// node interval that holds t (the first or last one outside the table): p(s) = Σ c_i s^i with
// s = (t − t_a)/h; position p, velocity p'/h, acceleration p''/h². Exact for polynomials of
// degree ≤ 5, so for (15)'s parabolas.
void ExtendedReference::Evaluate(const std::vector<Node>& nodes, double t, ReferenceSample* out) {
  auto upper = std::upper_bound(nodes.begin(), nodes.end(), t,
                                [](double value, const Node& n) { return value < n.t; });
  std::size_t i = static_cast<std::size_t>(std::distance(nodes.begin(), upper));
  i = std::clamp<std::size_t>(i, 1, nodes.size() - 1);
  const Node& a = nodes[i - 1];
  const Node& b = nodes[i];
  const double h = b.t - a.t;
  const double s = (t - a.t) / h;
  const Eigen::Index n = a.q.size();
  out->q.resize(n);
  out->v.resize(n);
  out->a.resize(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const double c0 = a.q(k);
    const double c1 = h * a.v(k);
    const double c2 = 0.5 * h * h * a.a(k);
    const double y = b.q(k) - (c0 + c1 + c2);
    const double v = h * b.v(k) - (c1 + 2.0 * c2);
    const double acc = h * h * b.a(k) - 2.0 * c2;
    const double c3 = 10.0 * y - 4.0 * v + 0.5 * acc;
    const double c4 = -15.0 * y + 7.0 * v - acc;
    const double c5 = 6.0 * y - 3.0 * v + 0.5 * acc;
    out->q(k) = c0 + s * (c1 + s * (c2 + s * (c3 + s * (c4 + s * c5))));
    out->v(k) = (c1 + s * (2.0 * c2 + s * (3.0 * c3 + s * (4.0 * c4 + s * 5.0 * c5)))) / h;
    out->a(k) = (2.0 * c2 + s * (6.0 * c3 + s * (12.0 * c4 + s * 20.0 * c5))) / (h * h);
  }
}

}  // namespace hytrack
