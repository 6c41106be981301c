#include "hytrack/solver/hybrid_arc.h"

#include <algorithm>
#include <new>
#include <utility>

namespace hytrack {

ExtendedState::ExtendedState(int n, bool reference) {
  const Eigen::Index n_reference = reference ? n : 0;
  Allocate(2 * n_reference + 2 * n);
  Bind(n_reference, n);
}

ExtendedState::ExtendedState(const ExtendedState& other) { Assign(other); }

ExtendedState::ExtendedState(ExtendedState&& other) noexcept { *this = std::move(other); }

ExtendedState& ExtendedState::Assign(const ExtendedState& other) {
  if (this != &other) {
    const Eigen::Index n_reference = other.r_q.size(), n = other.q.size(), size = 2 * n_reference + 2 * n;
    if (size > kInline) {
      heap_ = other.heap_;
    } else {
      heap_.resize(0);
      std::copy(other.inline_, other.inline_ + size, inline_);
    }
    Bind(n_reference, n);
  }
  return *this;
}

ExtendedState& ExtendedState::operator=(ExtendedState&& other) noexcept {
  if (this != &other) {
    if (2 * other.r_q.size() + 2 * other.q.size() > kInline) {
      heap_ = std::move(other.heap_);  // the block moves with its entries where they were
      Bind(other.r_q.size(), other.q.size());
    } else {
      Assign(other);  // inline: a copy, which allocates nothing
    }
    other.Reset();
  }
  return *this;
}

void ExtendedState::Allocate(Eigen::Index size) {
  if (size > kInline) {
    heap_.setZero(size);
  } else {
    heap_.resize(0);
    std::fill(inline_, inline_ + kInline, 0.0);
  }
}

void ExtendedState::Bind(Eigen::Index n_reference, Eigen::Index n) {
  // Placement new re-points an Eigen::Map (Eigen's documented way to change what it views).
  double* const p = 2 * n_reference + 2 * n > kInline ? heap_.data() : inline_;
  new (&r_q) Eigen::Map<Eigen::VectorXd>(n_reference > 0 ? p : nullptr, n_reference);
  new (&r_v) Eigen::Map<Eigen::VectorXd>(n_reference > 0 ? p + n_reference : nullptr, n_reference);
  new (&q) Eigen::Map<Eigen::VectorXd>(n > 0 ? p + 2 * n_reference : nullptr, n);
  new (&v) Eigen::Map<Eigen::VectorXd>(n > 0 ? p + 2 * n_reference + n : nullptr, n);
}

void ExtendedState::Reset() {
  heap_.resize(0);
  Bind(0, 0);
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
