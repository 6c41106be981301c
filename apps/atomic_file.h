#pragma once

#include <filesystem>
#include <string>

namespace hytrack::app {

/// Writes `content` to `path` through a temporary file in the same directory and a rename, so
/// that `path` holds either its old content or the complete new one, never a partial file.
/// @throws std::runtime_error naming the path when writing or renaming fails.
void WriteFileAtomically(const std::filesystem::path& path, const std::string& content);

/// The temporary name WriteFileAtomically() uses for `path` (for tools that write themselves,
/// such as gnuplot, followed by CommitTemporary()).
std::filesystem::path TemporaryPathFor(const std::filesystem::path& path);

/// Renames TemporaryPathFor(path) to path. @throws std::runtime_error on failure.
void CommitTemporary(const std::filesystem::path& path);

}  // namespace hytrack::app
