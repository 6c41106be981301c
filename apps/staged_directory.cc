#include "staged_directory.h"

#include <unistd.h>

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
