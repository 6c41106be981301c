#include "atomic_file.h"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include <unistd.h>

namespace hytrack::app {

std::filesystem::path TemporaryPathFor(const std::filesystem::path& path) {
  return path.parent_path() /
         ("." + path.filename().string() + ".tmp." + std::to_string(::getpid()));
}

void CommitTemporary(const std::filesystem::path& path) {
  std::error_code ec;
  std::filesystem::rename(TemporaryPathFor(path), path, ec);
  if (ec) {
    std::filesystem::remove(TemporaryPathFor(path));
    throw std::runtime_error("cannot write " + path.string() + ": " + ec.message());
  }
}

void WriteFileAtomically(const std::filesystem::path& path, const std::string& content) {
  const std::filesystem::path tmp = TemporaryPathFor(path);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) {
      throw std::runtime_error("cannot write " + path.string() + ": " + std::strerror(errno));
    }
    out << content;
    out.flush();
    if (!out) {
      out.close();
      std::filesystem::remove(tmp);
      throw std::runtime_error("cannot write " + path.string() + ": write failed");
    }
  }
  CommitTemporary(path);
}

}  // namespace hytrack::app
