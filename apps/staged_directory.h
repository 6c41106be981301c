#pragma once

#include <filesystem>

namespace hytrack::app {

/// An output directory that is filled under a temporary name next to its target and put in place
/// by Commit(), so that an existing output directory holds either the previous complete output
/// or the new complete output, never a mixture or a part. Without Commit() (an error, an
/// exception) the staging directory is removed and the target is untouched.
///
/// A process killed outright (kill -9, a second Ctrl-C) leaves its staging directory behind; the
/// next StagedDirectory for the same target removes those of processes that no longer exist.
///
/// To keep a mistyped --out from destroying unrelated files, an existing target is replaced only
/// when it is empty or was written by hytrack: it holds the marker file kMarker, or (output of
/// versions before the marker) a summary.json of hytrack's schema.
class StagedDirectory {
 public:
  static constexpr const char* kMarker = ".hytrack-output";

  /// Creates the staging directory.
  /// @throws std::runtime_error when `target` exists and is not a directory, is a non-empty
  ///         directory without the marker, or the staging directory cannot be created.
  explicit StagedDirectory(std::filesystem::path target);
  ~StagedDirectory();
  StagedDirectory(const StagedDirectory&) = delete;
  StagedDirectory& operator=(const StagedDirectory&) = delete;

  /// Where to write the files.
  const std::filesystem::path& path() const { return staging_; }
  const std::filesystem::path& target() const { return target_; }

  /// Replaces the target by the staging directory (two renames; the old output is removed
  /// last). @throws std::runtime_error when a rename fails, after restoring the old output.
  void Commit();

 private:
  std::filesystem::path target_;
  std::filesystem::path staging_;
  bool committed_ = false;
};

}  // namespace hytrack::app
