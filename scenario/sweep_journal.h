#pragma once

/// @file
/// The durable record of a sweep's finished points, so that a sweep killed outright
/// (kill -9, a node failure, the wall-time limit) or stopped by a signal can be resumed and ends
/// with the same rows, byte for byte, as a run that was never interrupted.
///
/// A journal is a directory: `definition.yaml` (SweepDefinition::Serialize()), a `lock` file
/// held by the process that leads the sweep, and one row file per process and session,
/// `rows-<session>-<rank>.tsv`. Each finished point is appended to its process's file with one
/// write(2) as a record of RowsPerPoint() lines `<point>\t<row>\n`, in increasing point order,
/// and fdatasync'd at most once a second. A kill -9 therefore loses at most the points still
/// running (and those finished after one that is still running: rows are delivered in order);
/// a crash of the machine loses at most the last second as well. A record cut short by a kill
/// is not a record: reading ignores it, and the rest of its file, and the point runs again.

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "hytrack/scenario/sweep_definition.h"

namespace hytrack {

class SweepJournal {
 public:
  /// The journal of a sweep that writes to `out`: the directory `<out>.journal` next to it.
  static std::filesystem::path DirectoryFor(const std::filesystem::path& out);

  /// The leading process (rank 0, or the only one) starts or resumes the journal at `dir`.
  /// A new sweep (`resume` false) refuses an existing journal (naming --resume); `resume` true
  /// continues the journal, after checking that its definition is `definition` (refused with
  /// the first difference), or starts a new one when there is none (`resumed()` says which).
  /// Holds an exclusive lock on the journal while alive (a second sweep into it is refused).
  /// @throws std::invalid_argument for a refusal, std::runtime_error when the files fail.
  static SweepJournal Lead(const std::filesystem::path& dir, const SweepDefinition& definition, bool resume);
  /// Another rank of the same sweep, after Lead() (same session), appends to its own file.
  static SweepJournal Follow(const std::filesystem::path& dir, const SweepDefinition& definition, int session,
                             int rank);

  SweepJournal(SweepJournal&& other) noexcept;
  SweepJournal& operator=(SweepJournal&&) = delete;
  SweepJournal(const SweepJournal&) = delete;
  ~SweepJournal();

  const std::filesystem::path& directory() const { return dir_; }
  int session() const { return session_; }
  /// Whether Lead() found a journal to continue.
  bool resumed() const { return resumed_; }
  /// Points recorded before this session (at Lead/Follow time).
  long done_count() const { return done_count_; }
  bool Done(long point) const { return done_[static_cast<std::size_t>(point)]; }
  /// The part's points not recorded before this session, in increasing order.
  std::vector<long> Missing() const;

  /// Records point `point`'s rows: `rows` is RowsPerPoint() CSV lines, each ending in '\n'.
  /// One write(2); points must come in increasing order within a session.
  /// @throws std::runtime_error when the write fails (the disk is full).
  void Append(long point, const std::string& rows);
  /// fdatasync's what Append() wrote. @throws std::runtime_error on failure.
  void Sync();

  /// Every complete record in the journal now (every rank's and session's file), in point
  /// order, once per point: `visit(point, rows)` (rows as given to Append). Reads the files as
  /// they are at the call, so the leading rank sees the others' rows once they stopped.
  /// Returns the number of points visited.
  long Replay(const std::function<void(long point, const std::string& rows)>& visit) const;

  /// Removes the journal directory (after the sweep's output is in place).
  void Remove();

 private:
  SweepJournal(std::filesystem::path dir, SweepDefinition definition, int session, int rank);
  void ReadDone();

  std::filesystem::path dir_;
  SweepDefinition definition_;
  int session_ = 1;
  int rank_ = 0;
  bool resumed_ = false;
  int lock_fd_ = -1;
  int rows_fd_ = -1;
  long last_point_ = -1;
  double last_sync_ = 0.0;
  bool unsynced_ = false;
  std::vector<bool> done_;
  long done_count_ = 0;
};

}  // namespace hytrack
