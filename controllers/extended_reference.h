#pragma once

/// @file
/// The extended references of reference spreading (Saccon, van de Wouw, Nijmeijer, CDC 2014):
/// for each impact t_k of the reference, the ante-impact reference continues the flight that
/// ends at t_k past it, through the constraint as if it were absent, on [t_k, t_k + Δ]; the
/// post-impact reference is the flight that starts at t_k run backwards, on [t_k − Δ, t_k].
/// Both keep the feedforward of their own flight (its piece just before, resp. after, t_k).
/// solver/extended_reference_builder.h builds them from a closed form or from the integrated
/// reference; this class stores and evaluates them, for a model of any n.

#include <string>
#include <vector>

#include <Eigen/Core>

namespace hytrack {

/// Where the extended references come from.
enum class ExtensionSource {
  kAuto,        ///< the problem's own reference: the closed form when it is analytic
  kIntegrated,  ///< the reference integrated under u_ff, its impacts located by the simulator
  kAnalytic,    ///< the closed form's flights (ReferenceTrajectory::Evaluate) continued
};

/// "auto", "integrated" or "analytic".
std::string ToString(ExtensionSource source);
/// @throws std::invalid_argument for another text.
ExtensionSource ParseExtensionSource(const std::string& text);

/// What a law asks of the extended references (TrackingLaw::ExtendedReferenceRequest()).
struct ExtensionRequest {
  /// Δ [s]; 0 means window_fraction × the shortest interval between reference impacts.
  double window = 0.0;
  /// Δ as a fraction of the shortest interval between reference impacts, in (0, 1/2]: the
  /// windows [t_k − Δ, t_k + Δ] of consecutive impacts then never overlap.
  double window_fraction = 0.25;
  ExtensionSource source = ExtensionSource::kAuto;
  /// Nodes per window of the quintic Hermite table (≥ 2; exact for flights that are polynomials
  /// of degree ≤ 5 in t, as (15)'s parabolas and the generated reference's quintics).
  int nodes = 65;

  /// window ≥ 0 and finite, window_fraction ∈ (0, 0.5], nodes ≥ 2. The message names the field,
  /// its value and the rule.
  bool IsValid(std::string* error) const;
};

/// A state of an extended reference and its acceleration (n entries each).
struct ReferenceSample {
  Eigen::VectorXd q, v, a;
};

/// The table of the extended references of every reference impact in a run's horizon.
class ExtendedReference {
 public:
  /// A point of an extension: t, q, v = q̇, a = v̇ (n entries each).
  struct Node {
    double t = 0.0;
    Eigen::VectorXd q, v, a;
  };
  /// The k-th reference impact: its time, the ante-impact extension on [time, time + Δ] and the
  /// post-impact one on [time − Δ, time], both with nodes in increasing t.
  struct Impact {
    double time = 0.0;
    std::vector<Node> ante;
    std::vector<Node> post;
  };

  /// @throws std::invalid_argument when a window is not positive or an extension has fewer than
  ///         2 nodes, nodes out of order or of different sizes.
  ExtendedReference(double window, std::vector<Impact> impacts, std::string source);

  double window() const { return window_; }
  /// The number of reference impacts tabulated (those in [t0, t_end + Δ]).
  int NumImpacts() const { return static_cast<int>(impacts_.size()); }
  /// t_k [s], k < NumImpacts().
  double ImpactTime(int k) const { return impacts_[k].time; }
  /// The ante-impact reference of impact k at t (meant for t ∈ [t_k, t_k + Δ]; the end
  /// intervals' polynomials extend it smoothly a little past both ends).
  void Ante(int k, double t, ReferenceSample* out) const { Evaluate(impacts_[k].ante, t, out); }
  /// The post-impact reference of impact k at t (meant for t ∈ [t_k − Δ, t_k]).
  void Post(int k, double t, ReferenceSample* out) const { Evaluate(impacts_[k].post, t, out); }
  /// The same, returned (allocates: for reports and tests, not for a law's right-hand side).
  ReferenceSample Ante(int k, double t) const {
    ReferenceSample s;
    Ante(k, t, &s);
    return s;
  }
  ReferenceSample Post(int k, double t) const {
    ReferenceSample s;
    Post(k, t, &s);
    return s;
  }
  /// One line for reports: the source, Δ and the number of impacts.
  const std::string& Describe() const { return source_; }

 private:
  static void Evaluate(const std::vector<Node>& nodes, double t, ReferenceSample* out);

  double window_;
  std::vector<Impact> impacts_;
  std::string source_;
};

}  // namespace hytrack
