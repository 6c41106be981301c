#include "hytrack/scenario/sweep_journal.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <algorithm>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>

namespace hytrack {
namespace fs = std::filesystem;
namespace {

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string Errno() { return std::strerror(errno); }

// rows-<session>-<rank>.tsv → session, or 0 for any other name.
int SessionOf(const fs::path& file) {
  const std::string name = file.filename().string();
  if (name.rfind("rows-", 0) != 0 || name.size() < 10 || name.substr(name.size() - 4) != ".tsv") return 0;
  const std::size_t dash = name.find('-', 5);
  if (dash == std::string::npos) return 0;
  try {
    return std::stoi(name.substr(5, dash - 5));
  } catch (const std::exception&) {
    return 0;
  }
}

std::vector<fs::path> RowFiles(const fs::path& dir) {
  std::vector<fs::path> files;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (SessionOf(it->path()) > 0) files.push_back(it->path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::string ReadText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// One row file read record by record. A line that is cut short (no newline at the end of the
// file) or does not start with "<point>\t", or a record with fewer lines than a point has, ends
// the file's valid part: that is what a kill in the middle of a write leaves.
class RecordReader {
 public:
  RecordReader(const fs::path& file, const SweepDefinition& d) : file_(file), definition_(d), in_(file, std::ios::binary) {}

  bool Next() {
    if (!in_) return false;
    std::string rows;
    long point = -1;
    for (long k = 0; k < definition_.RowsPerPoint(); ++k) {
      std::string line;
      if (!std::getline(in_, line) || in_.eof()) return Stop();
      const std::size_t tab = line.find('\t');
      if (tab == 0 || tab == std::string::npos || tab > 19 ||
          line.find_first_not_of("0123456789") != tab) {
        return Stop();
      }
      const long p = std::stol(line.substr(0, tab));
      if (k > 0 && p != point) return Stop();
      point = p;
      rows.append(line, tab + 1, std::string::npos);
      rows += '\n';
    }
    if (point >= definition_.Points() || !definition_.InPart(point)) {
      throw std::runtime_error(file_.string() + ": point " + std::to_string(point) +
                               " is not a point of this sweep (part " + std::to_string(definition_.part) + "/" +
                               std::to_string(definition_.parts) + " of " + std::to_string(definition_.Points()) + ")");
    }
    if (point <= point_) {
      throw std::runtime_error(file_.string() + ": point " + std::to_string(point) + " after point " +
                               std::to_string(point_) + " (a journal's points increase)");
    }
    point_ = point;
    rows_ = std::move(rows);
    return true;
  }
  long point() const { return point_; }
  const std::string& rows() const { return rows_; }

 private:
  bool Stop() {
    in_.setstate(std::ios::failbit);
    return false;
  }
  fs::path file_;
  const SweepDefinition& definition_;
  std::ifstream in_;
  long point_ = -1;
  std::string rows_;
};

}  // namespace

fs::path SweepJournal::DirectoryFor(const fs::path& out) {
  fs::path target = out;
  if (target.filename().empty()) target = target.parent_path();
  return target.parent_path() / (target.filename().string() + ".journal");
}

SweepJournal::SweepJournal(fs::path dir, SweepDefinition definition, int session, int rank)
    : dir_(std::move(dir)), definition_(std::move(definition)), session_(session), rank_(rank) {}

SweepJournal::SweepJournal(SweepJournal&& o) noexcept
    : dir_(std::move(o.dir_)),
      definition_(std::move(o.definition_)),
      session_(o.session_),
      rank_(o.rank_),
      resumed_(o.resumed_),
      lock_fd_(o.lock_fd_),
      rows_fd_(o.rows_fd_),
      last_point_(o.last_point_),
      last_sync_(o.last_sync_),
      unsynced_(o.unsynced_),
      done_(std::move(o.done_)),
      done_count_(o.done_count_) {
  o.lock_fd_ = o.rows_fd_ = -1;
}

SweepJournal::~SweepJournal() {
  if (rows_fd_ >= 0) {
    if (unsynced_) ::fdatasync(rows_fd_);
    ::close(rows_fd_);
  }
  if (lock_fd_ >= 0) ::close(lock_fd_);  // releases the lock
}

SweepJournal SweepJournal::Lead(const fs::path& dir, const SweepDefinition& definition, bool resume) {
  std::error_code ec;
  const fs::path definition_file = dir / "definition.yaml";
  const bool exists = fs::exists(definition_file, ec);
  if (!exists && !RowFiles(dir).empty()) {
    throw std::invalid_argument(dir.string() + " holds rows but no definition.yaml: not a journal hytrack can continue; "
                                "remove it to start over");
  }
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir)) throw std::runtime_error("cannot create the sweep journal " + dir.string() + ": " + ec.message());
  SweepJournal j(dir, definition, 1, 0);
  j.lock_fd_ = ::open((dir / "lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (j.lock_fd_ < 0) throw std::runtime_error("cannot open " + (dir / "lock").string() + ": " + Errno());
  if (::flock(j.lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    throw std::invalid_argument("another hytrack sweep is writing " + dir.string() + " (it holds its lock)");
  }
  for (const fs::path& f : RowFiles(dir)) j.session_ = std::max(j.session_, SessionOf(f) + 1);
  if (exists) {
    const SweepDefinition recorded = SweepDefinition::Parse(ReadText(definition_file), definition_file.string());
    j.definition_ = recorded;
    j.ReadDone();
    if (!resume) {
      throw std::invalid_argument(dir.string() + " holds an unfinished sweep (" + std::to_string(j.done_count_) + " of " +
                                  std::to_string(recorded.PartPoints()) +
                                  " points recorded): --resume continues it; remove the directory to start over");
    }
    const std::string difference = recorded.Difference(definition);
    if (!difference.empty()) {
      throw std::invalid_argument("--resume: the sweep recorded in " + dir.string() + " is not this one: " + difference +
                                  " (remove the directory to start over)");
    }
    j.resumed_ = true;
  } else {
    const fs::path temporary = dir / "definition.yaml.tmp";
    {
      std::ofstream out(temporary, std::ios::binary);
      out << definition.Serialize();
      out.close();
      if (!out) throw std::runtime_error("cannot write " + temporary.string());
    }
    fs::rename(temporary, definition_file, ec);
    if (ec) throw std::runtime_error("cannot write " + definition_file.string() + ": " + ec.message());
  }
  j.ReadDone();
  return j;
}

SweepJournal SweepJournal::Follow(const fs::path& dir, const SweepDefinition& definition, int session, int rank) {
  SweepJournal j(dir, definition, session, rank);
  const fs::path definition_file = dir / "definition.yaml";
  const std::string difference =
      SweepDefinition::Parse(ReadText(definition_file), definition_file.string()).Difference(definition);
  if (!difference.empty()) throw std::invalid_argument(dir.string() + " is not this sweep's journal: " + difference);
  j.ReadDone();
  return j;
}

void SweepJournal::ReadDone() {
  done_.assign(static_cast<std::size_t>(definition_.Points()), false);
  done_count_ = 0;
  for (const fs::path& f : RowFiles(dir_)) {
    if (SessionOf(f) >= session_) continue;  // this session's rows, which other ranks are writing
    RecordReader reader(f, definition_);
    while (reader.Next()) {
      if (!done_[static_cast<std::size_t>(reader.point())]) ++done_count_;
      done_[static_cast<std::size_t>(reader.point())] = true;
    }
  }
}

std::vector<long> SweepJournal::Missing() const {
  std::vector<long> missing;
  for (long p = definition_.part - 1; p < definition_.Points(); p += definition_.parts) {
    if (!done_[static_cast<std::size_t>(p)]) missing.push_back(p);
  }
  return missing;
}

void SweepJournal::Append(long point, const std::string& rows) {
  if (point <= last_point_) throw std::logic_error("SweepJournal::Append: points must increase");
  if (rows_fd_ < 0) {
    const fs::path file = dir_ / ("rows-" + std::to_string(session_) + "-" + std::to_string(rank_) + ".tsv");
    rows_fd_ = ::open(file.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (rows_fd_ < 0) throw std::runtime_error("cannot open " + file.string() + ": " + Errno());
    last_sync_ = Now();
  }
  last_point_ = point;
  const std::string prefix = std::to_string(point) + "\t";
  std::string record;
  record.reserve(rows.size() + prefix.size() * static_cast<std::size_t>(definition_.RowsPerPoint()));
  for (std::size_t start = 0; start < rows.size();) {
    const std::size_t end = rows.find('\n', start);
    const std::size_t stop = end == std::string::npos ? rows.size() : end + 1;
    record += prefix;
    record.append(rows, start, stop - start);
    start = stop;
  }
  for (std::size_t written = 0; written < record.size();) {
    const ssize_t n = ::write(rows_fd_, record.data() + written, record.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw std::runtime_error("writing the sweep journal " + dir_.string() + " failed: " + Errno());
    written += static_cast<std::size_t>(n);
  }
  unsynced_ = true;
  if (Now() - last_sync_ >= 1.0) Sync();
}

void SweepJournal::Sync() {
  if (rows_fd_ < 0 || !unsynced_) return;
  if (::fdatasync(rows_fd_) != 0) throw std::runtime_error("syncing the sweep journal " + dir_.string() + " failed: " + Errno());
  unsynced_ = false;
  last_sync_ = Now();
}

long SweepJournal::Replay(const std::function<void(long, const std::string&)>& visit) const {
  std::vector<std::unique_ptr<RecordReader>> readers;
  for (const fs::path& f : RowFiles(dir_)) {
    auto r = std::make_unique<RecordReader>(f, definition_);
    if (r->Next()) readers.push_back(std::move(r));
  }
  long visited = 0;
  while (!readers.empty()) {
    std::size_t best = 0;
    for (std::size_t i = 1; i < readers.size(); ++i) {
      if (readers[i]->point() < readers[best]->point()) best = i;
    }
    const long point = readers[best]->point();
    visit(point, readers[best]->rows());
    ++visited;
    for (std::size_t i = readers.size(); i-- > 0;) {  // every copy of the point (a rerun) is passed
      if (readers[i]->point() == point && !readers[i]->Next()) readers.erase(readers.begin() + static_cast<long>(i));
    }
  }
  return visited;
}

void SweepJournal::Remove() {
  if (rows_fd_ >= 0) ::close(rows_fd_);
  rows_fd_ = -1;
  unsynced_ = false;
  std::error_code ec;
  fs::remove_all(dir_, ec);
  if (lock_fd_ >= 0) ::close(lock_fd_);
  lock_fd_ = -1;
}

}  // namespace hytrack
