#include "arc_stream_writer.h"

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "comparison_report.h"
#include "hytrack/models/validation.h"
#include "interrupt_guard.h"

namespace hytrack::app {
namespace {

constexpr std::size_t kBufferBytes = 1 << 20;

std::FILE* Create(const std::filesystem::path& path) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) {
    throw std::runtime_error("cannot write " + path.string() + ": " + std::strerror(errno));
  }
  std::setvbuf(f, nullptr, _IOFBF, kBufferBytes);
  return f;
}

}  // namespace

ArcStreamWriter::ArcStreamWriter(const std::filesystem::path& dir, const std::string& name, const ArcLayout& layout,
                                 TrackingEvaluator* evaluator, RunProgress progress)
    : csv_path_(dir / (name + ".csv")),
      events_path_(dir / (name + ".events.csv")),
      layout_(layout),
      evaluator_(evaluator),
      progress_(std::move(progress)) {
  csv_ = Create(csv_path_);
  try {
    events_ = Create(events_path_);
  } catch (...) {
    std::fclose(csv_);
    throw;
  }
  Write(csv_, ArcCsvHeader(layout_) + "\n", csv_path_);
  Write(events_, EventCsvHeader(layout_) + "\n", events_path_);
}

ArcStreamWriter::~ArcStreamWriter() {
  if (csv_ != nullptr) std::fclose(csv_);
  if (events_ != nullptr) std::fclose(events_);
}

void ArcStreamWriter::Write(std::FILE* file, const std::string& text,
                            const std::filesystem::path& path) {
  if (!failure_.empty()) return;
  if (std::fwrite(text.data(), 1, text.size(), file) != text.size()) {
    failure_ = "cannot write " + path.string() + ": " + std::strerror(errno);
  }
}

void ArcStreamWriter::OnSample(const ArcSample& sample) {
  evaluator_->OnSample(sample);
  Write(csv_, ArcCsvRow(sample, evaluator_->last(), layout_), csv_path_);
}

void ArcStreamWriter::OnEvent(const HybridEvent& event) {
  evaluator_->OnEvent(event);
  Write(events_, EventCsvRow(event, layout_), events_path_);
}

bool ArcStreamWriter::KeepGoing(double t) {
  if (InterruptGuard::Received() != 0 || !failure_.empty()) return false;
  // The clock is read every 64th step only: a step costs about a microsecond.
  if (progress_.meter != nullptr && (++steps_ & 63) == 0) Report(t);
  return true;
}

void ArcStreamWriter::Report(double t) {
  ProgressMeter& meter = *progress_.meter;
  if (!meter.Due()) return;
  std::string detail = progress_.count > 1 ? "law " + std::to_string(progress_.index + 1) + "/" +
                                                 std::to_string(progress_.count) + " "
                                           : std::string();
  char where[160];
  std::snprintf(where, sizeof where, "'%s': t = %.6g of %.6g s", progress_.law.c_str(), t,
                progress_.t_end);
  detail += where;
  meter.Update(progress_.done_before + (t - progress_.t0), progress_.total, detail);
}

void ArcStreamWriter::Close() {
  for (auto [file, path] : {std::pair{&csv_, &csv_path_}, std::pair{&events_, &events_path_}}) {
    if (*file == nullptr) continue;
    const bool flushed = std::fflush(*file) == 0;
    const bool closed = std::fclose(*file) == 0;
    *file = nullptr;
    if ((!flushed || !closed) && failure_.empty()) {
      failure_ = "cannot write " + path->string() + ": " + std::strerror(errno);
    }
  }
  if (!failure_.empty()) throw std::runtime_error(failure_);
}

}  // namespace hytrack::app
