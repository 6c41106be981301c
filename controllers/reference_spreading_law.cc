#include "hytrack/controllers/reference_spreading_law.h"

#include <cmath>
#include <limits>
#include <utility>

#include "hytrack/controllers/computed_torque_pd.h"
#include "hytrack/models/validation.h"

namespace hytrack {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Times within this of each other are the same event (the simulator's stops land on them
// exactly; the slack only absorbs the rounding of t_k ± Δ).
double Slack(double t) { return 1e-12 * std::max(1.0, std::abs(t)); }

}  // namespace

ReferenceSpreadingOptions ReferenceSpreadingPreset(const std::string& name) {
  ReferenceSpreadingOptions options;
  options.interim = name == "reference-spreading";
  return options;
}

bool IsReferenceSpreadingName(const std::string& name) {
  return name == "reference-spreading" || name == "hybrid-pd";
}

bool ReferenceSpreadingOptions::IsValid(std::string* error) const {
  if (!CheckNonNegative("ReferenceSpreadingOptions", "detection_delay", detection_delay, error)) {
    return false;
  }
  return extension.IsValid(error);
}

ReferenceSpreadingLaw::ReferenceSpreadingLaw(const ControllerGains& gains,
                                             const ReferenceSpreadingOptions& options,
                                             std::string name)
    : gains_(gains), options_(options), name_(std::move(name)) {
  ThrowIfInvalid(gains_);
  ThrowIfInvalid(options_);
}

int SpreadingSchedule::Mode(double t, int reference_jumps, double last_plant_impact,
                            double previous_plant_impact) const {
  const double d = options.detection_delay;
  // Whether a plant impact at or after `from` has been detected by t.
  auto detected_since = [&](double from) {
    for (double tau : {last_plant_impact, previous_plant_impact}) {
      if (tau >= from - Slack(from) && tau + d <= t + Slack(t)) return true;
    }
    return false;
  };
  // The reference has jumped at t_k (its last impact) and the plant's impact that belongs to
  // t_k is not detected yet: the ante-impact reference, until t_k + Δ.
  const int last = reference_jumps - 1;
  if (last >= 0 && last < num_impacts) {
    const double tk = impact_time(last);
    if (t < tk + window - Slack(tk) && !detected_since(tk - window)) {
      return options.interim ? kSpreadInterimReference : kSpreadAnte;
    }
  }
  // The plant's impact is detected within the window before the reference's next impact.
  const int next = reference_jumps;
  if (next < num_impacts) {
    const double tk = impact_time(next);
    if (t >= tk - window - Slack(tk) && detected_since(tk - window)) {
      return options.interim ? kSpreadInterimPlant : kSpreadPost;
    }
  }
  return kSpreadNominal;
}

double SpreadingSchedule::NextTime(double t, int reference_jumps, double last_plant_impact,
                                   double previous_plant_impact) const {
  double next = kInf;
  const double d = options.detection_delay;
  if (d > 0.0) {
    for (double tau : {last_plant_impact, previous_plant_impact}) {
      if (tau + d > t + Slack(t)) next = std::min(next, tau + d);
    }
  }
  const int last = reference_jumps - 1;
  if (last >= 0 && last < num_impacts) {
    const double end = impact_time(last) + window;
    if (end > t + Slack(t)) next = std::min(next, end);
  }
  return next;
}

std::string SpreadingSchedule::ModeName(int mode) {
  switch (mode) {
    case kSpreadAnte:
      return "ante";
    case kSpreadPost:
      return "post";
    case kSpreadInterimReference:
      return "interim-r";
    case kSpreadInterimPlant:
      return "interim-x";
    default:
      return "nominal";
  }
}

SpreadingSchedule ReferenceSpreadingLaw::Schedule(const ExtendedReference& e) const {
  return SpreadingSchedule{options_, e.window(), e.NumImpacts(), [&e](int k) { return e.ImpactTime(k); }};
}

int ReferenceSpreadingLaw::HistoryMode(double t, const ImpactHistory& h) const {
  if (h.extended_reference == nullptr) return kNominal;
  return Schedule(*h.extended_reference).Mode(t, h.reference_jumps, h.last_plant_impact, h.previous_plant_impact);
}

double ReferenceSpreadingLaw::NextHistoryTime(double t, const ImpactHistory& h) const {
  if (h.extended_reference == nullptr) return kInf;
  return Schedule(*h.extended_reference).NextTime(t, h.reference_jumps, h.last_plant_impact, h.previous_plant_impact);
}

void ReferenceSpreadingLaw::Tracked(const LawInput& in, int mode, ReferenceSample* rho) const {
  const ExtendedReference* e = in.history.extended_reference;
  if (e != nullptr) {
    const int last = in.history.reference_jumps - 1;
    const int next = in.history.reference_jumps;
    if ((mode == kAnte || mode == kInterimReference) && last >= 0 && last < e->NumImpacts()) {
      return e->Ante(last, in.t, rho);
    }
    if (mode == kPost && next < e->NumImpacts()) return e->Post(next, in.t, rho);
  }
  rho->q = in.r_q;  // nominal, interim-x: r itself, r̈ of (7)
  rho->v = in.r_v;
  rho->a = in.r_a;
}

void ReferenceSpreadingLaw::Control(const LawInput& in, int mode, Eigen::Ref<Eigen::VectorXd> u) const {
  const bool interim = mode == kInterimReference || mode == kInterimPlant;
  const bool extended = in.history.extended_reference != nullptr && mode != kNominal && mode != kInterimPlant;
  if (!extended) return ComputedTorque(in, gains_.kp, gains_.kd, in.r_q, in.r_v, in.r_a, !interim, u);
  ReferenceSample rho;
  Tracked(in, mode, &rho);
  ComputedTorque(in, gains_.kp, gains_.kd, rho.q, rho.v, rho.a, !interim, u);
}

std::string ReferenceSpreadingLaw::ModeName(int mode) const {
  return SpreadingSchedule::ModeName(mode);
}

}  // namespace hytrack
