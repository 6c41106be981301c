#include "sweep_session.h"

#include <algorithm>
#include <chrono>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>

#ifdef HYTRACK_WITH_MPI
#include <mpi.h>
#endif

#include "atomic_file.h"
#include "hytrack/scenario/scenario_document.h"
#include "hytrack/scenario/sweep_journal.h"
#include "interrupt_guard.h"
#include "mat_file_writer.h"
#include "progress_meter.h"
#include "staged_directory.h"
#include "sweep_output.h"

namespace hytrack::app {
namespace {

// Under MPI: rank 0's values to every rank.
void Broadcast(int* values, int count, int ranks) {
#ifdef HYTRACK_WITH_MPI
  if (ranks > 1) MPI_Bcast(values, count, MPI_INT, 0, MPI_COMM_WORLD);
#else
  (void)values, (void)count, (void)ranks;
#endif
}

// Under MPI: the largest of every rank's values, at every rank (also a barrier).
void MaxOverRanks(int* values, int count, int ranks) {
#ifdef HYTRACK_WITH_MPI
  if (ranks > 1) MPI_Allreduce(MPI_IN_PLACE, values, count, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
#else
  (void)values, (void)count, (void)ranks;
#endif
}

std::string PartName(const SweepDefinition& d) { return std::to_string(d.part) + "/" + std::to_string(d.parts); }

// Rank 0: the output from the journal, in grid order (sweep.csv alone, the rows recorded so far,
// when the sweep is incomplete). `outcome`: the largest error code and signal over the ranks.
int WriteOutput(const SweepCommandOptions& o, const SweepDefinition& definition, SweepJournal& journal,
                StagedDirectory& staged, const int outcome[2], long recorded_before, double seconds, int ranks,
                const std::function<std::string(long, long)>& note_for) {
  std::ostream& err = std::cerr;
  const std::filesystem::path journal_dir = SweepJournal::DirectoryFor(o.out);
  try {
    const bool whole = definition.parts == 1;
    const long recorded = journal.Replay([](long, const std::string&) {});  // counts
    // A signal after the last point changes nothing: the sweep is complete.
    const bool complete = recorded == definition.PartPoints() && outcome[0] == 0;
    const long ran = recorded - recorded_before;
    SweepOutput output(staged.path(), definition, complete && whole, ModelUnits(definition));
    journal.Replay([&](long, const std::string& rows) { output.Add(rows); });
    if (!complete) {
      output.Finish(false);
      staged.Commit();  // sweep.csv alone: the rows recorded so far, in grid order
      const std::string why = outcome[1] != 0 ? std::string("interrupted by ") + InterruptGuard::Name(outcome[1])
                                              : std::string("stopped by an error");
      err << "hytrack sweep: " << why << " after " << recorded << " of " << definition.PartPoints() << " points"
          << (recorded_before > 0 ? " (" + std::to_string(ran) + " of them in this run)" : std::string()) << "; wrote their rows to "
          << (staged.target() / "sweep.csv").string() << "; `--resume` with the same arguments runs the other "
          << definition.PartPoints() - recorded << " from the journal " << journal_dir.string() << "\n";
      return outcome[1] != 0 ? InterruptGuard::ExitCode(outcome[1]) : 4;
    }
    std::string note;
    if (note_for) note += note_for(output.reference_failures(), output.rows());
    note += output.Finish(!o.no_plots);
    if (std::find(o.formats.begin(), o.formats.end(), "mat") != o.formats.end()) MatFileWriter::WriteSweep(staged.path());
    if (!whole) WriteFileAtomically(staged.path() / "part.yaml", definition.Serialize());
    staged.Commit();
    journal.Remove();
    const long runs = ran * definition.RowsPerPoint();
    std::cout << "sweep: " << (whole ? "" : "part " + PartName(definition) + ": " + std::to_string(definition.PartPoints()) + " of ")
              << definition.Points() << " points x " << definition.RowsPerPoint()
              << (definition.RowsPerPoint() == 1 ? " controller" : " controllers") << " = " << runs << " runs in "
              << seconds << " s (" << runs / std::max(seconds, 1e-9) << " runs/s, " << ranks
              << (ranks == 1 ? " process x " : " processes x ") << std::max(1, o.threads)
              << (std::max(1, o.threads) == 1 ? " thread)" : " threads)");
    if (recorded_before > 0) std::cout << "; " << recorded_before << " points were recorded before (--resume)";
    {
      std::cout << "; converged from";
      for (const std::string& law : definition.controllers) {
        const auto it = output.converged_by_law().find(law);
        std::cout << (law == definition.controllers.front() ? " " : ", ") << law << " "
                  << (it == output.converged_by_law().end() ? 0 : it->second);
      }
      std::cout << " of " << definition.Points() << " points";
    }
    std::cout << "\nwrote " << (staged.target() / "sweep.csv").string();
    if (whole) {
      std::cout << output.FiguresWritten(!o.no_plots) << "\n";
    } else {
      std::cout << " and part.yaml; join the " << definition.parts << " parts with `hytrack sweep-merge DIR... --out DIR`\n";
    }
    if (!note.empty()) err << note;
  } catch (const std::exception& e) {
    err << "hytrack sweep: " << e.what() << " (the journal " << journal_dir.string() << " is kept: --resume)\n";
    return 4;
  }
  return 0;
}

}  // namespace

std::vector<std::string> ModelUnits(const SweepDefinition& definition) {
  try {
    const Scenario s = ScenarioDocument::FromText(definition.scenario, definition.scenario_file).Build();
    std::vector<std::string> units;
    for (int i = 0; i < s.num_dofs(); ++i) units.push_back(s.model->CoordinateUnit(i));
    return units;
  } catch (const std::exception&) {
    return {};  // a Python model, or a file that no longer builds: labels without units
  }
}

std::pair<int, int> ParsePart(const std::string& text) {
  const std::size_t slash = text.find('/');
  auto fail = [&] {
    throw std::invalid_argument("--part = '" + text + "'. Violated constraint: K/N with integers 1 <= K <= N <= 1000000.");
  };
  if (slash == std::string::npos || slash == 0 || slash + 1 == text.size()) fail();
  const std::string k = text.substr(0, slash), n = text.substr(slash + 1);
  if (k.find_first_not_of("0123456789") != std::string::npos || n.find_first_not_of("0123456789") != std::string::npos ||
      k.size() > 7 || n.size() > 7) {
    fail();
  }
  const int part = std::stoi(k), parts = std::stoi(n);
  if (part < 1 || part > parts || parts > 1000000) fail();
  return {part, parts};
}

int RunSweepSession(const SweepCommandOptions& o, const SweepDefinition& definition, const SweepPointRunner& run,
                    int rank, int ranks, const std::function<std::string(long, long)>& note_for) {
  using Clock = std::chrono::steady_clock;
  std::ostream& err = std::cerr;
  const bool root = rank == 0;
  const std::filesystem::path journal_dir = SweepJournal::DirectoryFor(o.out);
  // SIGINT/SIGTERM (the caller's InterruptGuard; under mpirun every rank gets it): no new point
  // starts, the running ones finish and are journaled, and rank 0 writes the rows recorded so
  // far; a signal while the output is written does not cut it short. Under mpirun the job's exit
  // code is rank 0's: the other ranks wait until rank 0 has written the output and then exit 0,
  // since a rank that exits first with 143 makes the launcher abort rank 0 (Open MPI 4.1's mpirun
  // then also crashes in its own PMIx finalize).
  int early = InterruptGuard::Received();  // the same decision at every rank
  MaxOverRanks(&early, 1, ranks);
  if (early != 0) {
    if (root) {
      err << "hytrack sweep: interrupted by " << InterruptGuard::Name(early) << " before the sweep started; nothing was written\n";
    }
    return root ? InterruptGuard::ExitCode(early) : 0;
  }

  // Rank 0 checks --out and leads the journal; the others follow in the session it chose.
  std::unique_ptr<StagedDirectory> staged;
  std::optional<SweepJournal> journal;
  int status[2] = {0, 0};  // exit code, session
  if (root) {
    try {
      staged = std::make_unique<StagedDirectory>(o.out);
      if (o.resume && !std::filesystem::exists(journal_dir)) {
        err << "hytrack sweep: --resume: no journal at " << journal_dir.string() << ": the sweep starts from its first point\n";
      }
      journal.emplace(SweepJournal::Lead(journal_dir, definition, o.resume));
      status[1] = journal->session();
    } catch (const std::invalid_argument& e) {
      err << "hytrack sweep: " << e.what() << "\n";
      status[0] = 2;
    } catch (const std::exception& e) {
      err << "hytrack sweep: " << e.what() << "\n";
      status[0] = 4;
    }
  }
  Broadcast(status, 2, ranks);
  if (status[0] != 0) return status[0];
  if (!root) {
    try {
      journal.emplace(SweepJournal::Follow(journal_dir, definition, status[1], rank));
    } catch (const std::exception& e) {
      err << "hytrack sweep: rank " << rank << ": " << e.what() << "\n";
      status[0] = 4;
    }
  }
  int outcome[2] = {status[0], 0};  // an error code, the signal
  MaxOverRanks(outcome, 2, ranks);
  if (outcome[0] != 0) return outcome[0];

  // This rank's share of the points still missing: round-robin, so that a resumed sweep's
  // ranks get equal shares whatever was done before.
  const std::vector<long> missing = journal->Missing();
  std::vector<long> mine;
  for (std::size_t k = static_cast<std::size_t>(rank); k < missing.size(); k += static_cast<std::size_t>(ranks)) {
    mine.push_back(missing[k]);
  }
  const long recorded_before = journal->done_count();
  if (root && journal->resumed()) {
    err << "hytrack sweep: resuming from " << journal_dir.string() << ": " << recorded_before << " of "
        << definition.PartPoints() << " points recorded, " << missing.size() << " to run\n";
  }
  const auto start = Clock::now();
  {
    ProgressMeter progress("sweep", "points", o.progress_interval, 0.0, ranks);
    long done = 0;
    try {
      run(mine,
          [&](long point, const std::string& rows) {
            journal->Append(point, rows);
            ++done;
            if (root && progress.Due()) {
              progress.Update(static_cast<double>(done), static_cast<double>(mine.size()),
                              std::to_string(done) + "/" + std::to_string(mine.size()) + " points" +
                                  (ranks > 1 ? " (rank 0)" : ""));
            }
          },
          [] { return InterruptGuard::Received() == 0; });
      journal->Sync();
    } catch (const std::exception& e) {
      err << "hytrack sweep: " << (ranks > 1 ? "rank " + std::to_string(rank) + ": " : "") << e.what() << "\n";
      outcome[0] = 4;
    }
    progress.Finish();
    outcome[1] = InterruptGuard::Received();
  }
  if (!root) journal.reset();  // closed before rank 0 reads every file
  MaxOverRanks(outcome, 2, ranks);
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  int code = root ? WriteOutput(o, definition, *journal, *staged, outcome, recorded_before, seconds, ranks, note_for) : 0;
  Broadcast(&code, 1, ranks);  // the other ranks wait for rank 0's output
  return root ? code : 0;
}

}  // namespace hytrack::app
