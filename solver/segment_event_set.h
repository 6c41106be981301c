#pragma once

/// @file
/// (internal) The root functions of a hybrid segment (RootLayout): impacts of both copies (their
/// gaps g_N), lift-off (the contact force λ), the law's watched switching functions and a
/// sliding motion's exits, each with its companion, the rate that reveals its extrema. An
/// extremum where a function has crossed zero since the integrator's previous return is a root
/// that a step-end sign check missed; CertifyExtremum finds it.

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <vector>

#include "hytrack/solver/closed_loop_model.h"
#include "hytrack/solver/missed_root_search.h"
#include "hytrack/solver/root_layout.h"
#include "hytrack/solver/segment_integrator.h"

namespace hytrack {

template <int N>
class SegmentEventSet {
 public:
  using Model = ClosedLoopModel<N>;
  using Copies = typename Model::Copies;

  SegmentEventSet(Model& model, const SimulatorOptions& options)
      : model_(model),
        certify_(options.certify_roots),
        layout_(model.NumSwitching()),
        scratch_(static_cast<std::size_t>(layout_.Size())),
        g_(scratch_.size()),
        g_before_(scratch_.size()),
        dy_(static_cast<std::size_t>(model.Size())),
        yp_(dy_.size()),
        ym_(dy_.size()),
        y_before_(dy_.size()),
        used_(static_cast<std::size_t>(layout_.NumPrimaries()), 0),
        wanted_(used_.size(), 0) {}

  const RootLayout& layout() const { return layout_; }
  /// Fills system->root_directions and system->companion_of.
  void Describe(SegmentSystem* system) const {
    system->root_directions.assign(static_cast<std::size_t>(layout_.Size()), 0);
    system->companion_of.assign(static_cast<std::size_t>(layout_.Size()), -1);
    for (int slot = 0; slot < layout_.NumPrimaries(); ++slot) {
      system->companion_of[static_cast<std::size_t>(layout_.Companion(slot))] = slot;
      system->root_directions[static_cast<std::size_t>(slot)] = layout_.Direction(slot);
      system->root_directions[static_cast<std::size_t>(layout_.Companion(slot))] = layout_.CompanionDirection(slot);
    }
  }
  /// The integrator whose Ignores() tells which companions need not be computed.
  void set_integrator(const SegmentIntegrator* integrator) { integrator_ = integrator; }

  /// Freezes which root functions the current segment uses, from the model's phase and the
  /// integrator's Ignores(). Call it when a segment begins, before the integrator's Restart (so
  /// that a restart sees every companion) and again after it.
  void Freeze() {
    any_wanted_ = field_wanted_ = false;
    for (int slot = 0; slot < layout_.NumPrimaries(); ++slot) {
      const std::size_t k = static_cast<std::size_t>(slot);
      used_[k] = ComputeUsed(slot);
      wanted_[k] = certify_ && used_[k] && !(integrator_ != nullptr && integrator_->Ignores(layout_.Companion(slot)));
      any_wanted_ = any_wanted_ || wanted_[k];
      field_wanted_ = field_wanted_ || (wanted_[k] && slot >= RootLayout::kLiftOff);
    }
  }
  /// Whether a primary is a root function of the current segment (the others are held at 1).
  bool Used(int slot) const { return used_[static_cast<std::size_t>(slot)] != 0; }

  /// All root functions at (t, y): primaries and, with certify_roots, companions. 0, or −1 with
  /// the reason in the model's error().
  int Evaluate(double t, const double* y, double* g) {
    try {
      model_.Unpack(t, y, &copies_);
      const std::vector<double>* rates = nullptr;
      const bool switch_rates = field_wanted_ && model_.NumSwitching() > 0 && !model_.smooth();
      Primaries(t, &copies_, g, switch_rates ? &rates : nullptr);
      if (any_wanted_) {  // companions the integrator uses (it may decide some rigorously)
        // The gaps' rates W r_v and W v are closed forms; the others need the field.
        if (Used(RootLayout::kReference)) g[layout_.Companion(RootLayout::kReference)] = model_.NormalVelocity(copies_.r_q, copies_.r_v);
        if (Used(RootLayout::kPlant)) g[layout_.Companion(RootLayout::kPlant)] = model_.NormalVelocity(copies_.q, copies_.v);
        if (field_wanted_) {
          // The switching rates came with the field at this state: ẏ from it, else evaluated.
          const int flag = field_from_rates_ ? model_.FieldOfLastRates(t, copies_, y, dy_.data())
                                             : model_.RightHandSide(t, y, dy_.data());
          if (flag != 0) return -1;
          for (int slot = RootLayout::kLiftOff; slot < layout_.NumPrimaries(); ++slot) {
            if (!CompanionWanted(slot)) continue;
            const bool is_switch = slot >= RootLayout::kFirstSwitch && slot < layout_.ExitPositive();
            const int i = slot - RootLayout::kFirstSwitch;
            const double rate = is_switch && rates != nullptr ? (*rates)[static_cast<std::size_t>(i)]
                                                              : FiniteDifferenceRate(slot, t, y, dy_.data());
            // A switching function's companion is σṡ with σ its sign on the segment (RootLayout).
            g[layout_.Companion(slot)] = is_switch ? model_.phase().signs[static_cast<std::size_t>(i)] * rate : rate;
          }
        }
        // A companion that is exactly zero (a rate below rounding, e.g. the finite difference
        // over a flat stretch) reports +DBL_MIN: a root function that stays exactly zero at and
        // just after a root return is an error for CVODE (cvRcheck2), and ±DBL_MIN is lost in
        // any nonzero value.
        for (int slot = 0; slot < layout_.NumPrimaries(); ++slot) {
          double& c = g[layout_.Companion(slot)];
          if (c == 0.0) c = std::numeric_limits<double>::min();
        }
      }
      for (int i = 0; i < layout_.Size(); ++i) {
        if (!std::isfinite(g[i])) {
          model_.set_error("a root function is not finite at " + model_.Describe(t, copies_));
          return -1;
        }
      }
      return 0;
    } catch (const std::exception& e) {
      model_.set_error(std::string("the model threw in a root function: ") + e.what());
      return -1;
    }
  }

  /// After a root return at t that flagged `found`: if only companions (or nothing) fired and a
  /// primary has crossed zero since `since`, locates the earliest such root on the integrator's
  /// dense output, rewrites `found` to flag it, writes its state into y and its time into
  /// *t_root, and returns true.
  bool CertifyExtremum(const SegmentIntegrator& integrator, double since, double t, double* y, std::vector<int>* found,
                       double* t_root) {
    // A root return that flags no function at all (CVODE 6.4 does this when a crossing it
    // located ends a hair past zero) has every primary checked the same way.
    const bool any = std::any_of(found->begin(), found->end(), [](int f) { return f != 0; });
    model_.Unpack(t, y, &copies_);
    Primaries(t, &copies_, g_.data(), nullptr);
    if (!integrator.Dense(since, y_before_.data())) return false;
    model_.Unpack(since, y_before_.data(), &copies_);
    Primaries(since, &copies_, g_before_.data(), nullptr);
    MissedRoot best;
    int best_slot = -1;
    for (int slot = 0; slot < layout_.NumPrimaries(); ++slot) {
      if ((any && (*found)[static_cast<std::size_t>(layout_.Companion(slot))] == 0) || !Used(slot)) continue;
      const double before = g_before_[static_cast<std::size_t>(slot)], after = g_[static_cast<std::size_t>(slot)];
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
    (*found)[static_cast<std::size_t>(best_slot)] = g_before_[static_cast<std::size_t>(best_slot)] > 0.0 ? -1 : 1;
    std::copy(best.y.begin(), best.y.end(), y);
    *t_root = best.t;
    return true;
  }

 private:
  bool ComputeUsed(int slot) const {
    const SegmentPhase<N>& phase = model_.phase();
    if (slot == RootLayout::kReference) return model_.integrated();
    if (slot == RootLayout::kPlant) return !phase.contact;
    if (slot == RootLayout::kLiftOff) return phase.contact;
    if (slot >= layout_.ExitPositive()) return phase.sliding.active();
    const int i = slot - RootLayout::kFirstSwitch;
    return !model_.smooth() && !phase.sampled && phase.watched[static_cast<std::size_t>(i)] && phase.sliding.function != i;
  }
  // A used primary whose companion the integrator does not ignore.
  bool CompanionWanted(int slot) const { return wanted_[static_cast<std::size_t>(slot)] != 0; }

  // The primaries at (t, c). With `rates`, the switching functions come with their rates along
  // the field (one evaluation of it), *rates set when the law gives them.
  void Primaries(double t, Copies* c, double* g, const std::vector<double>** rates) {
    const SegmentPhase<N>& phase = model_.phase();
    field_from_rates_ = false;
    std::fill(g, g + layout_.Size(), 1.0);
    if (model_.integrated()) g[RootLayout::kReference] = model_.Gap(c->r_q);
    if (!phase.contact) g[RootLayout::kPlant] = model_.Gap(c->q);
    if (phase.contact) {
      g[RootLayout::kLiftOff] = model_.ContactForce(t, c);
      field_from_rates_ = c == &copies_;  // the field was evaluated at the state Evaluate unpacked
    }
    const int k = model_.NumSwitching();
    if (k > 0 && !model_.smooth()) {
      const std::vector<double>* s = nullptr;
      if (rates != nullptr) {
        field_from_rates_ = c == &copies_;  // the field was evaluated at the state Evaluate unpacked
        if (model_.SwitchingValuesAndRates(t, c, &s, &s_dot_)) *rates = &s_dot_;
      } else {
        s = &model_.SwitchingFunctionsAt(t, c);
      }
      // A switching function exactly at zero reports the segment's sign as ±DBL_MIN instead.
      // Integrators treat a root function that is zero where a segment starts as inactive until
      // it leaves zero, so after a switch reported at s_i = 0 exactly a crossing straight back
      // would go unseen and the run would continue in a mode that contradicts the sign of s_i.
      for (int i = 0; i < k; ++i) {
        const double value = (*s)[static_cast<std::size_t>(i)];
        if (phase.sliding.function == i) sliding_value_ = value;
        if (!Used(layout_.Switch(i))) continue;
        g[layout_.Switch(i)] =
            value == 0.0 ? phase.signs[static_cast<std::size_t>(i)] * std::numeric_limits<double>::min() : value;
      }
    }
    if (phase.sliding.active()) {
      // α = (−k s − ṡ₋)/(ṡ₊ − ṡ₋) reaches 1 where ṡ₊ + k s = 0 (F₊ turns away: leave into
      // s_i > 0) and 0 where ṡ₋ + k s = 0 (leave into s_i < 0). Those two are watched, not α
      // itself: they are smooth where α, a ratio, can spike within a step.
      const SurfaceRates across = model_.SlidingRates(t, c);
      const double ks = model_.sliding_stabilization() * sliding_value_;
      g[layout_.ExitPositive()] = -(across.positive + ks);  // 0 at α = 1
      g[layout_.ExitNegative()] = across.negative + ks;     // 0 at α = 0
    }
  }

  // The primary in `slot` alone: the finite-difference companions evaluate it twice per check.
  double Primary(int slot, double t, const double* y) {
    model_.Unpack(t, y, &probe_);
    Primaries(t, &probe_, scratch_.data(), nullptr);
    return scratch_[static_cast<std::size_t>(slot)];
  }

  // ġ by a central difference along the segment's field dy: for the primaries whose rate has no
  // closed form here (lift-off, the sliding exits, switching functions of a law without
  // SwitchingRates). Its rounding noise, ~ε·|g|/h, only moves where an extremum is reported.
  double FiniteDifferenceRate(int slot, double t, const double* y, const double* dy) {
    const double h = 6e-6 * std::max(1.0, std::abs(t));
    for (std::size_t k = 0; k < dy_.size(); ++k) {
      yp_[k] = y[k] + h * dy[k];
      ym_[k] = y[k] - h * dy[k];
    }
    return (Primary(slot, t + h, yp_.data()) - Primary(slot, t - h, ym_.data())) / (2.0 * h);
  }

  Model& model_;
  const bool certify_;
  const RootLayout layout_;
  const SegmentIntegrator* integrator_ = nullptr;
  std::vector<double> scratch_, g_, g_before_, dy_, yp_, ym_, y_before_, s_dot_;
  std::vector<char> used_, wanted_;  // per primary, frozen by Freeze()
  bool any_wanted_ = false;          // some companion is computed
  bool field_wanted_ = false;        // some companion needs the segment's field
  double sliding_value_ = 0.0;       // s of the sliding motion's surface at the last evaluation
  Copies copies_, probe_;
  bool field_from_rates_ = false;  // the last Primaries at copies_ evaluated the field (SwitchingValuesAndRates)
};

}  // namespace hytrack
