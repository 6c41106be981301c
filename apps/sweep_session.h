#pragma once

#include <functional>
#include <string>
#include <vector>

#include "hytrack/scenario/sweep_definition.h"
#include "sweep_command.h"

namespace hytrack::app {

/// Runs the given points (increasing) and gives each point's rows (RowsPerPoint() CSV lines) to
/// `deliver` in that order, from one thread; asks `keep_going` before each new point and stops
/// when it says false (the points running finish and are delivered).
using SweepPointRunner = std::function<void(const std::vector<long>& points,
                                            const std::function<void(long point, const std::string& rows)>& deliver,
                                            const std::function<bool()>& keep_going)>;

/// The part of `hytrack sweep` that 1-DOF and n-DOF sweeps share once their definition is
/// known: the journal (SweepJournal at `<out>.journal`: started, or continued with
/// --resume after checking the definition), this process's share of the points still missing
/// (the part's points not in the journal, split round-robin over the MPI ranks), every point's
/// rows journaled as it is delivered, SIGINT/SIGTERM on every rank (the points running finish,
/// then each rank stops), and at rank 0 the output written from the journal in grid order
/// (SweepOutput): the whole sweep with its figures, a part's sweep.csv and part.yaml, or after
/// a signal the rows recorded so far (the journal stays for --resume). The journal is removed
/// once the complete output is in place.
///
/// The caller holds an InterruptGuard (from before the sweep's validation, so that a signal
/// then is an orderly stop too). `note_for` gives extra lines for stderr from the finished output (1-DOF: runs ended by the
/// reference). Returns the exit code: 0, 2 (refused: a journal of another sweep, an unfinished
/// journal without --resume), 4 (output not written), 128 + signal. Under MPI that is rank 0's
/// code; the other ranks return it only for an error before the points run, and otherwise wait
/// until rank 0 has written the output and return 0 (the caller's guard then has
/// InterruptGuard::Repeat::kRecord, so that mpirun's own abort signal cannot kill rank 0).
int RunSweepSession(const SweepCommandOptions& options, const SweepDefinition& definition,
                    const SweepPointRunner& run, int rank, int ranks,
                    const std::function<std::string(long reference_failures, long rows)>& note_for = nullptr);

/// "K/N" → {K, N}. @throws std::invalid_argument naming --part and the rule.
std::pair<int, int> ParsePart(const std::string& text);

/// The units of the coordinates of the model `definition`'s scenario describes, for the
/// figures' labels; empty when it does not build here (a model given from Python).
std::vector<std::string> ModelUnits(const SweepDefinition& definition);

}  // namespace hytrack::app
