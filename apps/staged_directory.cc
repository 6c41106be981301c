#include "staged_directory.h"

#include <signal.h>
#include <unistd.h>

#include <cerrno>

#include <fstream>
#include <stdexcept>
#include <string>
#include <system_error>

namespace hytrack::app {
namespace fs = std::filesystem;
namespace {

fs::path Sibling(const fs::path& target, const char* tag) {
  const fs::path parent = target.has_parent_path() ? target.parent_path() : fs::path(".");
  return parent / ("." + target.filename().string() + "." + tag + "-" + std::to_string(::getpid()));
}

// Written by hytrack: the marker, or (before the marker existed) a summary.json of hytrack's
// schema.
bool WrittenByHytrack(const fs::path& dir) {
  std::error_code ec;
  if (fs::exists(dir / StagedDirectory::kMarker, ec)) return true;
  std::ifstream summary(dir / "summary.json");
  std::string text(1 << 20, '\0');  // hytrack's summaries are a few kB
  summary.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(summary.gcount()));
  return text.find("\"schema_version\"") != std::string::npos &&
         text.find("\"controllers\"") != std::string::npos;
}

// Removes what a killed hytrack left next to `target` (a second Ctrl-C or kill -9 in a long
// run): .<name>.staging-<pid> and .<name>.old-<pid> of processes that no longer exist.
void RemoveLeftovers(const fs::path& target) {
  const fs::path parent = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::error_code ec;
  for (const char* tag : {"staging", "old"}) {
    const std::string prefix = "." + target.filename().string() + "." + tag + "-";
    for (fs::directory_iterator it(parent, ec), end; !ec && it != end; it.increment(ec)) {
      const std::string name = it->path().filename().string();
      if (name.rfind(prefix, 0) != 0) continue;
      const std::string digits = name.substr(prefix.size());
      if (digits.empty() || digits.size() > 9 ||
          digits.find_first_not_of("0123456789") != std::string::npos) {
        continue;
      }
      const long pid = std::stol(digits);
      if (pid > 0 && ::kill(static_cast<pid_t>(pid), 0) == -1 && errno == ESRCH) {
        std::error_code ignored;
        fs::remove_all(it->path(), ignored);
      }
    }
  }
}

}  // namespace

StagedDirectory::StagedDirectory(fs::path target) : target_(std::move(target)) {
  if (target_.filename().empty()) target_ = target_.parent_path();  // "out/" → "out"
  std::error_code ec;
  if (fs::exists(target_, ec)) {
    if (!fs::is_directory(target_, ec)) {
      throw std::runtime_error("--out " + target_.string() + ": exists and is not a directory");
    }
    if (!fs::is_empty(target_, ec) && !WrittenByHytrack(target_)) {
      throw std::runtime_error("--out " + target_.string() +
                               ": refusing to replace a non-empty directory that hytrack did not "
                               "write (it has no " + kMarker + " file); choose a new directory");
    }
  }
  if (target_.has_parent_path()) fs::create_directories(target_.parent_path(), ec);
  RemoveLeftovers(target_);
  staging_ = Sibling(target_, "staging");
  fs::remove_all(staging_, ec);
  if (!fs::create_directory(staging_, ec)) {
    throw std::runtime_error("cannot create the staging directory " + staging_.string() + ": " +
                             ec.message());
  }
  std::ofstream(staging_ / kMarker) << "written by hytrack; the directory is replaced as a whole\n";
}

StagedDirectory::~StagedDirectory() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
}

void StagedDirectory::Commit() {
  std::error_code ec;
  const fs::path old = Sibling(target_, "old");
  fs::remove_all(old, ec);
  const bool had_target = fs::exists(target_, ec);
  if (had_target) {
    fs::rename(target_, old, ec);
    if (ec) throw std::runtime_error("cannot move the old " + target_.string() + " aside: " + ec.message());
  }
  fs::rename(staging_, target_, ec);
  if (ec) {
    const std::string why = ec.message();
    if (had_target) fs::rename(old, target_, ec);
    throw std::runtime_error("cannot put " + target_.string() + " in place: " + why);
  }
  committed_ = true;
  if (had_target) fs::remove_all(old, ec);
}

}  // namespace hytrack::app
