#include "comparison_output.h"

#include "arc_stream_writer.h"
#include "atomic_file.h"
#include "comparison_report.h"
#include "figure_writer.h"
#include "hytrack/controllers/tracking_evaluator.h"
#include "mat_file_writer.h"

namespace hytrack::app {

std::string ComparisonOutput::Write(const std::filesystem::path& dir, const Scenario& scenario,
                                    const std::vector<ControllerRun>& runs) const {
  const std::string note = FigureWriter(dir).Write(scenario, runs, render);
  nlohmann::json summary = SummaryJson(scenario, runs);
  if (!not_run.empty()) summary["not_run"] = not_run;
  const std::string text = summary.dump(2) + "\n";
  WriteFileAtomically(dir / "summary.json", text);
  if (mat) {
    std::vector<std::string> laws;
    for (const ControllerRun& run : runs) laws.push_back(run.spec.name);
    MatFileWriter(dir, laws).Write(text);
  }
  return note;
}

void WriteRunFiles(const std::filesystem::path& dir, const Scenario& scenario, const ControllerRun& run) {
  // The rows' measures come from an evaluator fed as the streamed run feeds it.
  TrackingEvaluationOptions options = EvaluationOptionsFor(scenario, run.spec);
  options.keep_series = false;
  TrackingEvaluator evaluator(scenario.Yardstick(), options, scenario.t0, scenario.t_end);
  ArcStreamWriter writer(dir, run.spec.name, ArcLayout::Of(scenario), &evaluator);
  // The streamed run gives each event before the rows after it; the CSV and the event log are
  // separate files, so their order relative to each other does not matter.
  for (const HybridEvent& event : run.result.arc.events) writer.OnEvent(event);
  for (const ArcSample& sample : run.result.arc.samples) writer.OnSample(sample);
  writer.Close();
}

}  // namespace hytrack::app
