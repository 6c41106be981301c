#pragma once

#include <functional>
#include <string>

#include "hytrack/controllers/controller_gains.h"
#include "hytrack/controllers/extended_reference.h"
#include "hytrack/controllers/tracking_law.h"

namespace hytrack {

/// The options of reference spreading and of the hybrid PD (ReferenceSpreadingLaw).
struct ReferenceSpreadingOptions {
  /// The interim mode of QP-based reference spreading (van Steen et al., ACC 2022): between the
  /// first and the second of the two impacts that belong to one reference impact t_k (the
  /// reference's and the plant's detected one), u keeps the ante-impact feedforward and drops
  /// the velocity feedback (position feedback on the ante-impact reference stays).
  bool interim = false;
  /// The plant's impact is detected this long after it happens (a force threshold, a filter)
  /// [s] ≥ 0: the switch to the post-impact reference waits for the detection.
  double detection_delay = 0.0;
  /// The extended references' window Δ and source.
  ExtensionRequest extension;

  /// detection_delay finite and ≥ 0, and extension.IsValid(); the message names the field, its
  /// value and the rule.
  bool IsValid(std::string* error) const;
};

/// The modes of reference spreading.
enum SpreadingMode { kSpreadNominal = 0, kSpreadAnte = 1, kSpreadPost = 2, kSpreadInterimReference = 3, kSpreadInterimPlant = 4 };

/// The mode rule of reference spreading: the reference's impacts t_k (k < num_impacts, the
/// k-th after t0) with window Δ, and what is known of the impacts so far.
struct SpreadingSchedule {
  const ReferenceSpreadingOptions& options;
  double window;
  int num_impacts;
  std::function<double(int)> impact_time;

  /// The mode at t (see ReferenceSpreadingLaw).
  int Mode(double t, int reference_jumps, double last_plant_impact, double previous_plant_impact) const;
  /// The next time after t at which Mode() may change without an impact: a detection, the end of
  /// the last reference impact's window; +infinity when none.
  double NextTime(double t, int reference_jumps, double last_plant_impact, double previous_plant_impact) const;
  /// The name of a mode: "nominal", "ante", "post", "interim-r", "interim-x".
  static std::string ModeName(int mode);
};

/// The presets of the two registered names: "reference-spreading" (interim mode on) and
/// "hybrid-pd" (off); the defaults otherwise.
ReferenceSpreadingOptions ReferenceSpreadingPreset(const std::string& name);
/// True for "reference-spreading" and "hybrid-pd".
bool IsReferenceSpreadingName(const std::string& name);

/// Reference spreading (Saccon, van de Wouw, Nijmeijer, CDC 2014) in computed-torque form on the
/// reference of the plant's own (detected) contact state, for a model of any n:
///   u = M(x)(ρ̈ − K_p (x_q − ρ_q) − K_d (x_v − ρ_v)) + h(t, x)
/// (for the 1-DOF plant: u = −f(t, x) + ρ̈ − k_p (x1 − ρ1) − k_d (x2 − ρ2)), where ρ is
///   mode nominal: the reference r itself (both copies have had the impacts of t_k, or neither);
///   mode ante:    the reference jumped at t_k, the plant's impact is not detected yet: the
///                 ante-impact reference (the flight before t_k continued) on [t_k, t_k + Δ];
///   mode post:    the plant's impact is detected in [t_k − Δ, t_k] before the reference's:
///                 the post-impact reference (the flight after t_k run backwards);
///   modes interim-r, interim-x (ReferenceSpreadingOptions::interim): in place of ante and post,
///                 ρ is the ante-impact reference (after t_k its extension, before t_k r itself)
///                 and K_d is dropped.
/// A plant impact belongs to the reference impact t_k whose window [t_k − Δ, t_k + Δ] holds it;
/// one outside every window changes nothing (the law tracks r, as PD does), and once t_k + Δ
/// has passed the law tracks r whether or not the plant has jumped. The extended references
/// are the simulator's (ImpactHistory::extended_reference, built for the law's request).
///
/// The hybrid PD with acceleration feedforward and impact detection (Incremona, Saccon, Ferrara,
/// Nijmeijer) is the same law without the interim mode: its error is defined from the detected
/// impact, with the detection delay of a force threshold. hytrack registers both names over this
/// one class ("reference-spreading": interim mode on; "hybrid-pd": off).
class ReferenceSpreadingLaw final : public TrackingLaw {
 public:
  enum Mode {
    kNominal = kSpreadNominal,
    kAnte = kSpreadAnte,
    kPost = kSpreadPost,
    kInterimReference = kSpreadInterimReference,
    kInterimPlant = kSpreadInterimPlant,
  };

  /// @throws std::invalid_argument when `gains` or `options` is not valid.
  ReferenceSpreadingLaw(const ControllerGains& gains, const ReferenceSpreadingOptions& options,
                        std::string name = "reference-spreading");

  std::string Name() const override { return name_; }
  double Restitution() const override { return gains_.restitution; }
  bool UsesImpactHistory() const override { return true; }
  int HistoryMode(double t, const ImpactHistory& history) const override;
  double NextHistoryTime(double t, const ImpactHistory& history) const override;
  const ExtensionRequest* ExtendedReferenceRequest() const override { return &options_.extension; }
  void Control(const LawInput& in, int mode, Eigen::Ref<Eigen::VectorXd> u) const override;
  std::string ModeName(int mode) const override;

  const ControllerGains& gains() const { return gains_; }
  const ReferenceSpreadingOptions& options() const { return options_; }

  /// The reference ρ the law tracks in `mode` at the input's time: r itself, or an extension.
  void Tracked(const LawInput& in, int mode, ReferenceSample* rho) const;

 private:
  // The mode rule on the impacts of `e`.
  SpreadingSchedule Schedule(const ExtendedReference& e) const;

  ControllerGains gains_;
  ReferenceSpreadingOptions options_;
  std::string name_;
};

}  // namespace hytrack
