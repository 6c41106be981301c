#include "hytrack/solver/mechanical_run.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

#include <Eigen/Cholesky>

#include "hytrack/models/validation.h"

namespace hytrack {

using Eigen::VectorXd;

bool MechanicalRun::RatesAcross(double t, const double* y, const PlantTerms& x, int i, int mode_positive, int mode_negative,
                                SurfaceRates* rates, VectorXd* u_positive, VectorXd* u_negative) const {
  VectorXd rq, rv, ra;
  Reference(t, y, &rq, &rv, &ra);
  Eigen::MatrixXd B;
  model_.CalcInputMatrix(x.q, &B);
  const Eigen::LLT<Eigen::MatrixXd> llt(x.M);
  std::vector<double> s_dot(static_cast<std::size_t>(p_.law->NumSwitchingFunctions()));
  double* out[2] = {&rates->positive, &rates->negative};
  VectorXd* inputs[2] = {u_positive, u_negative};
  const int modes[2] = {mode_positive, mode_negative};
  for (int side = 0; side < 2; ++side) {
    *inputs[side] = Saturate(LawInput(t, y, x, modes[side]));
    const VectorXd a = llt.solve(B * *inputs[side] - x.h);
    if (!p_.law->SwitchingRates(model_, t, rq, rv, ra, x.q, x.v, a, s_dot.data())) return false;
    *out[side] = s_dot[static_cast<std::size_t>(i)];
  }
  return true;
}

VectorXd MechanicalRun::SlidingInput(double t, const double* y, const PlantTerms& x, double* alpha) const {
  SurfaceRates rates;
  VectorXd u_positive, u_negative;
  RatesAcross(t, y, x, sliding_.function, sliding_.mode_positive, sliding_.mode_negative, &rates, &u_positive, &u_negative);
  VectorXd rq, rv, ra;
  Reference(t, y, &rq, &rv, &ra);
  std::vector<double> s(static_cast<std::size_t>(num_switching_));
  p_.law->SwitchingFunctions(model_, t, rq, rv, x.q, x.v, s.data());
  double a = SlidingWeight(s[static_cast<std::size_t>(sliding_.function)], rates, o_.sliding_stabilization);
  if (!std::isfinite(a)) a = 0.5;
  if (alpha != nullptr) *alpha = a;
  const double w = std::clamp(a, 0.0, 1.0);
  return w * u_positive + (1.0 - w) * u_negative;
}

int MechanicalRun::ModeAt(double t, const VectorXd& rq, const VectorXd& rv, const VectorXd& xq, const VectorXd& xv,
                          int current) const {
  const int k = p_.law->NumSwitchingFunctions();
  if (k == 0) return 0;
  std::vector<double> s(static_cast<std::size_t>(k));
  std::vector<int> signs(s.size());
  p_.law->SwitchingFunctions(model_, t, rq, rv, xq, xv, s.data());
  for (std::size_t i = 0; i < s.size(); ++i) signs[i] = s[i] >= 0.0 ? 1 : -1;
  return p_.law->NextMode(signs.data(), current);
}

void MechanicalRun::SetSwitchSigns(double t, const double* y) {
  if (num_switching_ == 0) return;
  const std::vector<double> s = SwitchingValues(t, y);
  switch_sign_.resize(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) switch_sign_[i] = s[i] >= 0.0 ? 1 : -1;
}

std::vector<double> MechanicalRun::SwitchingValues(double t, const double* y) const {
  VectorXd rq, rv, ra;
  Reference(t, y, &rq, &rv, &ra);
  std::vector<double> s(static_cast<std::size_t>(p_.law->NumSwitchingFunctions()));
  VectorXd xq, xv;
  LawState(y, &xq, &xv);
  p_.law->SwitchingFunctions(model_, t, rq, rv, xq, xv, s.data());
  return s;
}

bool MechanicalRun::SidesOf(const std::vector<int>& signs, int i, int current, int* mode_positive, int* mode_negative) const {
  std::vector<int> side = signs;
  side[static_cast<std::size_t>(i)] = 1;
  *mode_positive = p_.law->NextMode(side.data(), current);
  side[static_cast<std::size_t>(i)] = -1;
  *mode_negative = p_.law->NextMode(side.data(), current);
  return *mode_positive != *mode_negative;
}

void MechanicalRun::StartMode(double t, const double* y) {
  if (uses_history_) mode_ = p_.law->HistoryMode(t, history_);
  if (num_switching_ == 0) return;
  VectorXd rq, rv, ra;
  Reference(t, y, &rq, &rv, &ra);
  VectorXd xq, xv;
  LawState(y, &xq, &xv);
  const std::vector<double> s = SwitchingValues(t, y);
  std::vector<int> signs(s.size());
  double scale = 0.0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    signs[i] = s[i] >= 0.0 ? 1 : -1;
    scale = std::max(scale, std::abs(s[i]));
  }
  const double V = p_.law->Lyapunov(model_, t, rq, rv, xq, xv, 0);
  const double zero = 64.0 * std::numeric_limits<double>::epsilon() * (std::isfinite(V) ? std::max(V, scale) : scale);
  for (int i = 0; i < num_switching_ && !implementation().sampled(); ++i) {
    int mode_positive = 0, mode_negative = 0;
    if (std::abs(s[static_cast<std::size_t>(i)]) > zero || !SidesOf(signs, i, -1, &mode_positive, &mode_negative)) continue;
    SurfaceRates rates;
    VectorXd up, um;
    if (!RatesAcross(t, y, Terms(t, xq, xv), i, mode_positive, mode_negative, &rates, &up, &um)) continue;
    if (ClassifySurface(rates) == SurfaceKind::kAttractive && !contact_ && o_.switching == SwitchingRule::kFilippov) {
      sliding_ = Sliding{i, mode_positive, mode_negative};
      mode_ = mode_positive;
      Event(t, EventKind::kSlidingStart, EventCopy::kNone, static_cast<double>(i));
      return;
    }
    signs[static_cast<std::size_t>(i)] = rates.positive > 0.0 ? 1 : -1;  // the side the flow goes to
  }
  mode_ = p_.law->NextMode(signs.data(), -1);  // no mode yet
}

bool MechanicalRun::SelectMode(double t, const double* y) {
  if (uses_history_ && !implementation().sampled()) return SetMode(t, p_.law->HistoryMode(t, history_));
  if (num_switching_ == 0) return true;
  const std::vector<double> s = SwitchingValues(t, y);
  std::vector<int> signs(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) signs[i] = s[i] >= 0.0 ? 1 : -1;
  EndSliding(t);  // a jump ends a sliding motion
  const int mode = p_.law->NextMode(signs.data(), mode_);
  if (mode == mode_) return true;
  SetMode(t, mode);
  return CountSwitch(t);
}

bool MechanicalRun::CountSwitch(double t) {
  switch_times_.push_back(t);
  const std::size_t limit = static_cast<std::size_t>(o_.chattering_switches);
  if (switch_times_.size() <= limit) return true;
  switch_times_.erase(switch_times_.begin(), switch_times_.end() - static_cast<long>(limit) - 1);
  return t - switch_times_.front() > o_.chattering_window;
}

void MechanicalRun::EndSliding(double t) {
  if (!sliding_.active()) return;
  Event(t, EventKind::kSlidingEnd, EventCopy::kNone, static_cast<double>(sliding_.function));
  sliding_ = Sliding();
}

bool MechanicalRun::HandleSwitching(double t, const double* y, const int* found) {
  VectorXd xq, xv;
  LawState(y, &xq, &xv);
  const std::vector<double> s = SwitchingValues(t, y);
  std::vector<int> signs(s.size());
  bool fired = false;
  for (int i = 0; i < num_switching_; ++i) {
    const int crossed = found[4 + i];
    fired = fired || (crossed != 0 && i != sliding_.function);
    signs[static_cast<std::size_t>(i)] = crossed != 0 ? (crossed > 0 ? 1 : -1) : (s[static_cast<std::size_t>(i)] >= 0.0 ? 1 : -1);
  }
  if (sliding_.active()) {
    const int i = sliding_.function;
    const bool leave_positive = found[4 + num_switching_] != 0, leave_negative = found[5 + num_switching_] != 0;
    if (!leave_positive && !leave_negative) {
      // Another function crossed: the motion goes on unless the modes on the surface's two
      // sides change (law (12): γ_r changing sign selects the other surface).
      int mode_positive = 0, mode_negative = 0;
      SidesOf(signs, i, mode_, &mode_positive, &mode_negative);
      if (!fired || (mode_positive == sliding_.mode_positive && mode_negative == sliding_.mode_negative)) return true;
    }
    int side = leave_positive ? 1 : -1;
    if (!leave_positive && !leave_negative) {  // the partition changed: s_i takes F₊'s side
      SurfaceRates rates;
      VectorXd up, um;
      RatesAcross(t, y, Terms(t, xq, xv), i, sliding_.mode_positive, sliding_.mode_negative, &rates, &up, &um);
      side = rates.positive >= 0.0 ? 1 : -1;
    }
    EndSliding(t);
    signs[static_cast<std::size_t>(i)] = side;
    return SetMode(t, p_.law->NextMode(signs.data(), mode_)) && CountSwitch(t);
  }
  if (!contact_) {
    for (int i = 0; i < num_switching_; ++i) {
      int mode_positive = 0, mode_negative = 0;
      if (found[4 + i] == 0 || !SidesOf(signs, i, mode_, &mode_positive, &mode_negative)) continue;
      SurfaceRates rates;
      VectorXd up, um;
      if (!RatesAcross(t, y, Terms(t, xq, xv), i, mode_positive, mode_negative, &rates, &up, &um) ||
          ClassifySurface(rates) != SurfaceKind::kAttractive) {
        continue;
      }
      if (o_.switching == SwitchingRule::kStop) {
        std::ostringstream m;
        m << "a sliding motion begins on the switching surface s_" << i << " = 0 between modes " << mode_positive << " and "
          << mode_negative << " (ds/dt = " << rates.positive << " and " << rates.negative << ") at t = " << FormatShortest(t)
          << "; solver.switching = stop ends the run here";
        stop_reason_ = m.str();
        return false;
      }
      sliding_ = Sliding{i, mode_positive, mode_negative};
      mode_ = mode_positive;  // recorded as the mode on the side s_i > 0 (as 1-DOF)
      Event(t, EventKind::kSlidingStart, EventCopy::kNone, static_cast<double>(i));
      return CountSwitch(t);
    }
  }
  const int mode = p_.law->NextMode(signs.data(), mode_);
  return mode == mode_ || (SetMode(t, mode) && CountSwitch(t));
}

bool MechanicalRun::SetMode(double t, int mode) {
  if (mode == mode_) return true;
  mode_ = mode;
  Event(t, EventKind::kModeSwitch, EventCopy::kNone, static_cast<double>(mode));
  return true;
}

void MechanicalRun::ResolveMissedSwitch(const SegmentIntegrator& integrator, double t_step, double* t_new,
                                        std::vector<double>* y_new, int* found) const {
  const int k = num_switching_;
  if (k == 0 || switch_sign_.empty()) return;
  auto value = [&](double t, const double* y, int i) {
    return switch_sign_[static_cast<std::size_t>(i)] * SwitchingValues(t, y)[static_cast<std::size_t>(i)];
  };
  std::vector<double> y(y_new->size());
  double best = *t_new;
  int slot = -1;
  for (int i = 0; i < k; ++i) {
    if (found[6 + k + i] == 0) continue;
    found[6 + k + i] = 0;
    if (found[4 + i] != 0 || value(*t_new, y_new->data(), i) >= 0.0) continue;  // reported, or no dip
    double lo = t_step, hi = *t_new;
    for (int n = 0; n < 200 && hi - lo > 4.0 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::abs(hi)); ++n) {
      const double mid = 0.5 * (lo + hi);
      if (!integrator.Dense(mid, y.data())) break;
      (value(mid, y.data(), i) > 0.0 ? lo : hi) = mid;
    }
    if (hi < best || slot < 0) {
      best = hi;
      slot = i;
    }
  }
  if (slot < 0 || !integrator.Dense(best, y.data())) return;
  if (best < *t_new) {  // an earlier event than the step's: what was found at its end comes later
    for (std::size_t j = 0; j < 4 + static_cast<std::size_t>(k) + 2; ++j) found[j] = 0;
  }
  *t_new = best;
  *y_new = y;
  found[4 + slot] = -switch_sign_[static_cast<std::size_t>(slot)];
}

}  // namespace hytrack
