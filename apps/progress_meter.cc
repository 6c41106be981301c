#include "progress_meter.h"

#include <cstdio>
#include <iostream>

#include <unistd.h>

namespace hytrack::app {

ProgressMeter::ProgressMeter(std::string label, std::string unit, double interval, double quiet_for,
                             double rate_factor)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      interval_(interval),
      quiet_for_(quiet_for),
      rate_factor_(rate_factor),
      tty_(::isatty(2) != 0) {}

ProgressMeter::~ProgressMeter() { Finish(); }

double ProgressMeter::Elapsed() const {
  return std::chrono::duration<double>(Clock::now() - start_).count();
}

bool ProgressMeter::Due() const {
  const double elapsed = Elapsed();
  return elapsed >= quiet_for_ && elapsed - last_print_ >= (tty_ ? 0.2 : interval_);
}

void ProgressMeter::Update(double done, double total, const std::string& detail) {
  const bool last = done >= total;
  // The end is always shown: a bar already on screen, or a meter that is never quiet (sweeps).
  const bool show_end = last && (open_bar_ || quiet_for_ == 0.0);
  if (!show_end && !Due()) return;
  const double elapsed = Elapsed();
  last_print_ = elapsed;
  const double rate = elapsed > 0.0 ? done / elapsed : 0.0;
  const double eta = rate > 0.0 ? (total - done) / rate : 0.0;
  const double percent = total > 0.0 ? 100.0 * done / total : 100.0;
  char line[320];
  if (tty_) {
    const int width = 30;
    const int filled = total > 0.0 ? static_cast<int>(width * done / total) : width;
    std::snprintf(line, sizeof line, "\r[%-*s] %3.0f%%  %s  %.4g %s/s  ETA %.0f s ", width,
                  std::string(filled, '#').c_str(), percent, detail.c_str(), rate * rate_factor_,
                  unit_.c_str(), eta);
    std::cerr << line << std::flush;
    open_bar_ = true;
    if (last) Finish();
  } else {
    std::snprintf(line, sizeof line, "%s: %s (%.0f%%), %.4g %s/s, ETA %.0f s\n", label_.c_str(),
                  detail.c_str(), percent, rate * rate_factor_, unit_.c_str(), eta);
    std::cerr << line << std::flush;
  }
}

void ProgressMeter::Finish() {
  if (open_bar_) std::cerr << "\n" << std::flush;
  open_bar_ = false;
}

}  // namespace hytrack::app
