#include "hytrack/solver/segment_event_set.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>

#include "hytrack/solver/missed_root_search.h"

namespace hytrack {

SegmentEventSet::SegmentEventSet(const ClosedLoopModel& model, const SimulatorOptions& options)
    : model_(model),
      certify_(options.certify_roots),
      layout_(model.NumSwitching()),
      scratch_(layout_.Size()),
      g_(layout_.Size()),
      g_before_(layout_.Size()),
      rates_(model.NumSwitching()),
      s_dot_(model.NumSwitching()),
      used_(layout_.NumPrimaries(), 0),
      wanted_(layout_.NumPrimaries(), 0) {}

void SegmentEventSet::Freeze() {
  any_wanted_ = field_wanted_ = false;
  for (int slot = 0; slot < layout_.NumPrimaries(); ++slot) {
    used_[slot] = ComputeUsed(slot);
    wanted_[slot] = certify_ && used_[slot] &&
                    !(integrator_ != nullptr && integrator_->Ignores(layout_.Companion(slot)));
    any_wanted_ = any_wanted_ || wanted_[slot];
    field_wanted_ = field_wanted_ || (wanted_[slot] && slot >= RootLayout::kLiftOff);
  }
}

void SegmentEventSet::Describe(SegmentSystem* system) const {
  system->root_directions.assign(layout_.Size(), 0);
  system->companion_of.assign(layout_.Size(), -1);
  for (int slot = 0; slot < layout_.NumPrimaries(); ++slot) {
    system->companion_of[layout_.Companion(slot)] = slot;
    system->root_directions[slot] = layout_.Direction(slot);
    system->root_directions[layout_.Companion(slot)] = layout_.CompanionDirection(slot);
  }
}

bool SegmentEventSet::ComputeUsed(int slot) const {
  const SegmentPhase& phase = model_.phase();
  if (slot == RootLayout::kReference) return model_.integrated();
  if (slot == RootLayout::kPlant) return !phase.stuck;
  if (slot == RootLayout::kLiftOff) return phase.stuck;
  if (slot >= layout_.ExitPositive()) return phase.sliding.active();
  const int i = slot - RootLayout::kFirstSwitch;
  return !model_.smooth() && !phase.sampled && phase.watched[i] && phase.sliding.function != i;
}

void SegmentEventSet::Primaries(double t, const double* q, double* g) const {
  const SegmentPhase& phase = model_.phase();
  State r, x;
  model_.Unpack(t, q, &r, &x);
  std::fill(g, g + layout_.Size(), 1.0);
  if (model_.integrated()) g[RootLayout::kReference] = r(0);
  if (!phase.stuck) g[RootLayout::kPlant] = x(0);
  if (phase.stuck) {
    const ModelTerms m = model_.Terms(t, r, x);
    g[RootLayout::kLiftOff] = m.f_x + model_.Control(t, r, x, m);
  }
  if (model_.NumSwitching() > 0 && !model_.smooth()) {
    const std::vector<double>& s = model_.SwitchingFunctions(t, r, x);
    // A switching function exactly at zero reports the segment's sign as ±DBL_MIN instead.
    // Integrators treat a root function that is zero where a segment starts as inactive until
    // it leaves zero, so after a switch reported at s_i = 0 exactly a crossing straight back
    // would go unseen and the run would continue in a mode that contradicts the sign of s_i.
    for (int i = 0; i < model_.NumSwitching(); ++i) {
      if (!Used(layout_.Switch(i))) continue;
      g[layout_.Switch(i)] =
          s[i] == 0.0 ? phase.signs[i] * std::numeric_limits<double>::min() : s[i];
    }
  }
  if (phase.sliding.active()) {
    const SurfaceRates rates = model_.SlidingRates(t, r, x);
    g[layout_.ExitPositive()] = -rates.positive;  // 0 at α = 1
    g[layout_.ExitNegative()] = rates.negative;   // 0 at α = 0
  }
}

// The primary in `slot` alone: the finite-difference companions evaluate it twice per check.
double SegmentEventSet::Primary(int slot, double t, const double* y) const {
  if (slot >= RootLayout::kFirstSwitch && slot < layout_.ExitPositive()) {
    Primaries(t, y, scratch_.data());
    return scratch_[slot];
  }
  State r, x;
  model_.Unpack(t, y, &r, &x);
  if (slot == RootLayout::kReference) return r(0);
  if (slot == RootLayout::kPlant) return x(0);
  if (slot == RootLayout::kLiftOff) {
    const ModelTerms m = model_.Terms(t, r, x);
    return m.f_x + model_.Control(t, r, x, m);
  }
  const SurfaceRates rates = model_.SlidingRates(t, r, x);
  return slot == layout_.ExitPositive() ? -rates.positive : rates.negative;
}

// ġ by a central difference along the segment's field dy: for the primaries whose rate has no
// closed form here (lift-off, the sliding exits, switching functions of a law without
// SwitchingRates). Its rounding noise, ~ε·|g|/h, only moves where an extremum is reported.
double SegmentEventSet::FiniteDifferenceRate(int slot, double t, const double* y,
                                             const double* dy) const {
  const double h = 6e-6 * std::max(1.0, std::abs(t));
  double yp[4], ym[4];
  for (int k = 0; k < model_.Size(); ++k) {
    yp[k] = y[k] + h * dy[k];
    ym[k] = y[k] - h * dy[k];
  }
  return (Primary(slot, t + h, yp) - Primary(slot, t - h, ym)) / (2.0 * h);
}

int SegmentEventSet::Evaluate(double t, const double* q, double* g) {
  try {
    Primaries(t, q, g);
    if (any_wanted_) {  // companions the integrator uses (it may decide some rigorously)
      // The companions: ġ along the segment's field (exact for r1, x1 and a law's s_i). r2 and
      // x2 are the state itself; the others need the field.
      State r, x, dr, dx;
      model_.Unpack(t, q, &r, &x);
      if (model_.integrated()) g[layout_.Companion(RootLayout::kReference)] = r(1);
      if (!model_.phase().stuck) g[layout_.Companion(RootLayout::kPlant)] = x(1);
      if (field_wanted_) {
        model_.Derivatives(t, r, x, &dr, &dx);
        double dq[4];
        model_.Pack(dr, dx, dq);
        const bool have_rates = model_.NumSwitching() > 0 && !model_.smooth() &&
                                model_.controller().SwitchingRates(t, r, x, dr, dx, rates_.data());
        for (int slot = RootLayout::kLiftOff; slot < layout_.NumPrimaries(); ++slot) {
          if (!CompanionWanted(slot)) continue;
          const bool is_switch = slot >= RootLayout::kFirstSwitch && slot < layout_.ExitPositive();
          const double rate = is_switch && have_rates ? rates_[slot - RootLayout::kFirstSwitch]
                                                      : FiniteDifferenceRate(slot, t, q, dq);
          // A switching function's companion is σṡ with σ its sign on the segment (RootLayout).
          g[layout_.Companion(slot)] =
              is_switch ? model_.phase().signs[slot - RootLayout::kFirstSwitch] * rate : rate;
        }
      }
      // A companion that is exactly zero (a rate below rounding, e.g. the finite difference
      // over a flat stretch) reports +DBL_MIN: a root function that stays exactly zero at and
      // just after a root return is an error for CVODE (cvRcheck2), and ±DBL_MIN is lost in any
      // nonzero value.
      for (int slot = 0; slot < layout_.NumPrimaries(); ++slot) {
        double& c = g[layout_.Companion(slot)];
        if (c == 0.0) c = std::numeric_limits<double>::min();
      }
    }
    for (int i = 0; i < layout_.Size(); ++i) {
      if (!std::isfinite(g[i])) {
        State r, x;
        model_.Unpack(t, q, &r, &x);
        model_.set_error("a root function is not finite at " + DescribeState(t, r, x));
        return -1;
      }
    }
    return 0;
  } catch (const std::exception& e) {
    model_.set_error(std::string("the model threw in a root function: ") + e.what());
    return -1;
  }
}

bool SegmentEventSet::CertifyExtremum(const SegmentIntegrator& integrator, double since,
                                      double t, double* y, std::vector<int>* found,
                                      double* t_root) {
  // A root return that flags no function at all (CVODE 6.4 does this when a crossing it
  // located ends a hair past zero) has every primary checked the same way.
  const bool any = std::any_of(found->begin(), found->end(), [](int f) { return f != 0; });
  Primaries(t, y, g_.data());
  double y_before[4];
  if (!integrator.Dense(since, y_before)) return false;
  Primaries(since, y_before, g_before_.data());
  MissedRoot best;
  int best_slot = -1;
  for (int slot = 0; slot < layout_.NumPrimaries(); ++slot) {
    if ((any && (*found)[layout_.Companion(slot)] == 0) || !Used(slot)) continue;
    const double before = g_before_[slot], after = g_[slot];
    const int direction = layout_.Direction(slot);
    const bool down = before > 0.0 && after < 0.0 && direction <= 0;
    const bool up = before < 0.0 && after > 0.0 && direction >= 0;
    if (!down && !up) continue;
    MissedRoot root;
    const RootFunction g = [this, slot](double tt, const double* yy) { return Primary(slot, tt, yy); };
    if (!LocateMissedRoot(integrator, model_.Size(), g, since, before, t, after, &root)) continue;
    if (best_slot < 0 || root.t < best.t) {
      best = root;
      best_slot = slot;
    }
  }
  if (best_slot < 0) return false;
  std::fill(found->begin(), found->end(), 0);
  (*found)[best_slot] = g_before_[best_slot] > 0.0 ? -1 : 1;
  std::copy(best.y, best.y + model_.Size(), y);
  *t_root = best.t;
  return true;
}

}  // namespace hytrack
