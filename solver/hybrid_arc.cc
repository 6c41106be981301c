#include "hytrack/solver/hybrid_arc.h"

#include <new>
#include <utility>

namespace hytrack {

ExtendedState::ExtendedState(int n, bool reference) : storage_((reference ? 4 : 2) * n) {
  storage_.setZero();  // (malloc and a fill: calloc is slower for these small blocks)
  Bind(reference ? n : 0, n);
}

ExtendedState::ExtendedState(const ExtendedState& other) : storage_(other.storage_) {
  Bind(other.r_q.size(), other.q.size());
}

ExtendedState::ExtendedState(ExtendedState&& other) noexcept : storage_(std::move(other.storage_)) {
  Bind(other.r_q.size(), other.q.size());  // the storage moved with its entries where they were
  other.storage_.resize(0);
  other.Bind(0, 0);
}

ExtendedState& ExtendedState::operator=(const ExtendedState& other) {
  if (this != &other) {
    storage_ = other.storage_;
    Bind(other.r_q.size(), other.q.size());
  }
  return *this;
}

ExtendedState& ExtendedState::operator=(ExtendedState&& other) noexcept {
  if (this != &other) {
    storage_ = std::move(other.storage_);
    Bind(other.r_q.size(), other.q.size());
    other.storage_.resize(0);
    other.Bind(0, 0);
  }
  return *this;
}

void ExtendedState::Bind(Eigen::Index n_reference, Eigen::Index n) {
  // Placement new re-points an Eigen::Map (Eigen's documented way to change what it views).
  double* const p = storage_.data();
  new (&r_q) Eigen::Map<Eigen::VectorXd>(n_reference > 0 ? p : nullptr, n_reference);
  new (&r_v) Eigen::Map<Eigen::VectorXd>(n_reference > 0 ? p + n_reference : nullptr, n_reference);
  new (&q) Eigen::Map<Eigen::VectorXd>(n > 0 ? p + 2 * n_reference : nullptr, n);
  new (&v) Eigen::Map<Eigen::VectorXd>(n > 0 ? p + 2 * n_reference + n : nullptr, n);
}

std::string ToString(EventKind kind) {
  switch (kind) {
    case EventKind::kImpact: return "impact";
    case EventKind::kModeSwitch: return "mode_switch";
    case EventKind::kBreakpoint: return "breakpoint";
    case EventKind::kZeno: return "zeno";
    case EventKind::kStick: return "stick";
    case EventKind::kLiftOff: return "lift_off";
    case EventKind::kSlidingStart: return "sliding_start";
    case EventKind::kSlidingEnd: return "sliding_end";
  }
  return "unknown";
}

std::string ToString(EventCopy copy) {
  switch (copy) {
    case EventCopy::kNone: return "none";
    case EventCopy::kReference: return "reference";
    case EventCopy::kPlant: return "plant";
    case EventCopy::kBoth: return "both";
  }
  return "unknown";
}

std::string ToString(SampleKind kind) {
  switch (kind) {
    case SampleKind::kGrid: return "grid";
    case SampleKind::kPreJump: return "pre_jump";
    case SampleKind::kPostJump: return "post_jump";
    case SampleKind::kEnd: return "end";
    case SampleKind::kStart: return "start";
  }
  return "unknown";
}

namespace {

std::vector<double> ImpactTimesOf(const std::vector<HybridEvent>& events, EventCopy copy) {
  std::vector<double> times;
  for (const HybridEvent& e : events) {
    if (e.kind == EventKind::kImpact && (e.copy == copy || e.copy == EventCopy::kBoth)) {
      times.push_back(e.t);
    }
  }
  return times;
}

}  // namespace

std::vector<double> HybridArc::ReferenceImpactTimes() const {
  return ImpactTimesOf(events, EventCopy::kReference);
}

std::vector<double> HybridArc::PlantImpactTimes() const {
  return ImpactTimesOf(events, EventCopy::kPlant);
}

std::vector<StickingInterval> HybridArc::StickingIntervals() const {
  std::vector<StickingInterval> intervals;
  for (const HybridEvent& e : events) {
    if (e.kind == EventKind::kStick) {
      intervals.push_back({e.value, -1.0});
    } else if (e.kind == EventKind::kLiftOff && !intervals.empty() && intervals.back().open()) {
      intervals.back().end = e.t;
    }
  }
  return intervals;
}

std::vector<SlidingInterval> HybridArc::SlidingIntervals() const {
  std::vector<SlidingInterval> intervals;
  for (const HybridEvent& e : events) {
    if (e.kind == EventKind::kSlidingStart) {
      intervals.push_back({e.t, -1.0, e.sliding.function, e.sliding.mode_positive,
                           e.sliding.mode_negative, e.sliding, SlidingInfo()});
    } else if (e.kind == EventKind::kSlidingEnd && !intervals.empty() && intervals.back().open()) {
      if (e.t - intervals.back().start <= ShortestSlidingMotion(e.t)) {
        intervals.pop_back();  // rounding at a switching function's root: no motion
        continue;
      }
      intervals.back().end = e.t;
      intervals.back().exit = e.sliding;
    }
  }
  return intervals;
}

long HybridArc::Count(EventKind kind) const {
  long n = 0;
  for (const HybridEvent& e : events) n += e.kind == kind ? 1 : 0;
  return n;
}

}  // namespace hytrack
