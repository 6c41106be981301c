#pragma once

// What the command-line tests share: run `hytrack` with arguments and read what it printed.

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace hytrack::cli_test {

namespace fs = std::filesystem;

struct CliRun {
  int code = -1;
  std::string output;  // stdout and stderr
};

// A path in the temporary directory that no other test process uses.
inline fs::path Temp(const std::string& name) {
  return fs::temp_directory_path() / ("hytrack_cli_test_" + std::to_string(::getpid()) + "_" + name);
}

inline std::string Read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs `hytrack ARGS` with stdout and stderr captured; its exit code and output.
inline CliRun Hytrack(const std::string& args) {
  const fs::path log = Temp("log");
  const std::string cmd = std::string(HYTRACK_CLI) + " " + args + " > " + log.string() + " 2>&1";
  CliRun r;
  r.code = WEXITSTATUS(std::system(cmd.c_str()));
  r.output = Read(log);
  return r;
}

}  // namespace hytrack::cli_test
