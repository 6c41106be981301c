#include "hytrack/solver/arc_recorder.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "hytrack/models/validation.h"
#include "hytrack/solver/contact_phase.h"
#include "hytrack/solver/event_coincidence.h"

namespace hytrack {

ArcRecorder::ArcRecorder(const HybridProblem& problem, const SimulatorOptions& options,
                         const ClosedLoopModel& model, ArcObserver* observer, HybridArc* arc)
    : problem_(problem), options_(options), model_(model), observer_(observer), arc_(arc) {
  if (options_.output_dt > 0.0 && options_.output_from > problem_.t0) {
    next_grid_ =
        static_cast<long>(std::ceil((options_.output_from - problem_.t0) / options_.output_dt));
  }
}

bool ArcRecorder::GridCovers(double t) const {
  return options_.output_dt > 0.0 && options_.output_from <= t;
}

void ArcRecorder::Record(double t, int j_r, int j_x, const State& r, const State& x,
                         SampleKind kind) {
  const SegmentPhase& phase = model_.phase();
  ArcSample s;
  s.t = t;
  s.j_r = j_r;
  s.j_x = j_x;
  s.r = r;
  s.x = x;
  s.mode = model_.smooth() ? model_.controller().SelectMode(t, r, x) : phase.mode;
  s.sliding_mode = phase.sliding.active() ? phase.sliding.mode_negative : -1;
  if (options_.record_inputs) {
    try {
      const ModelTerms m = model_.Terms(t, r, x);
      s.u = model_.Control(t, r, x, m);
      s.lambda = ContactForce(m.f_x + s.u, phase.stuck);  // (2)
    } catch (const std::exception&) {
      s.u = s.lambda = std::numeric_limits<double>::quiet_NaN();
    }
  }
  s.kind = kind;
  recorded_ = true;
  last_recorded_ = t;
  if (observer_ != nullptr) {
    observer_->OnSample(s);
  } else {
    arc_->samples.push_back(s);
  }
}

void ArcRecorder::Log(const HybridEvent& event) {
  if (observer_ != nullptr) {
    observer_->OnEvent(event);
  } else {
    arc_->events.push_back(event);
  }
}

void ArcRecorder::GridUpTo(double t, int j_r, int j_x, const State& r, const State& x,
                           const SegmentIntegrator* integrator) {
  if (options_.output_dt <= 0.0) return;
  const double end = problem_.t_end + Coincidence(problem_.t_end);
  for (;;) {
    const double tg = problem_.t0 + static_cast<double>(next_grid_) * options_.output_dt;
    if (tg > t || tg > end) return;
    State rg = r, xg = x;
    if (integrator != nullptr) {
      double y[4];
      if (!integrator->Dense(tg, y)) {
        throw std::runtime_error("dense output failed at the grid time " + FormatShortest(tg));
      }
      model_.Unpack(tg, y, &rg, &xg);
    }
    Record(tg, j_r, j_x, rg, xg, SampleKind::kGrid);
    ++next_grid_;
  }
}

}  // namespace hytrack
