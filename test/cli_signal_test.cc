// Long runs and signals at the command line: a run streamed to its CSV in flat memory, a CSV
// that cannot fit refused, and SIGINT/SIGTERM stopping compare, simulate and sweep with the
// output so far written.

#include <sys/resource.h>
#include <sys/statvfs.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_helpers.h"

namespace hytrack {
namespace {

namespace fs = std::filesystem;

using cli_test::CliRun;
using cli_test::Hytrack;
using cli_test::Read;
using cli_test::Temp;

// A child `hytrack <args>` (output to `log`) that the test can signal and whose peak resident set
// it can read.
struct Child {
  pid_t pid = -1;
  int code = -1;       // the exit status, or 128 + signal when killed
  long peak_kb = 0;    // ru_maxrss of the child
};

Child Spawn(const std::string& args, const fs::path& log) {
  Child c;
  c.pid = ::fork();
  if (c.pid == 0) {
    const std::string cmd = "exec " + std::string(HYTRACK_CLI) + " " + args + " > " + log.string() + " 2>&1";
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return c;
}

void Wait(Child* c) {
  int status = 0;
  rusage usage{};
  ::wait4(c->pid, &status, 0, &usage);
  c->code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  c->peak_kb = usage.ru_maxrss;
}

// Rows and events are streamed to disk, the lists of summary.json stop at list_cap (10 000)
// entries: the peak resident set of a 10^5 s run is that of a 3.1·10^4 s one (both past the
// cap; the paper's reference impacts every 3 s), and the summary says how much it left out.
TEST(CompareCommand, LongRunStreamsInFlatMemory) {
  auto run = [](const std::string& t_end) {
    const fs::path out = Temp("flat_" + t_end);
    Child c = Spawn("compare --reference analytic --controllers dissipative --dt 1 --no-plots --t-end " +
                        t_end + " --out " + out.string(), Temp("flat_log"));
    Wait(&c);
    EXPECT_EQ(c.code, 0) << Read(Temp("flat_log"));
    return std::pair{c.peak_kb, out};
  };
  const auto [short_kb, short_out] = run("3.1e4");
  const auto [long_kb, long_out] = run("1e5");
#if defined(__SANITIZE_ADDRESS__)
  // AddressSanitizer's quarantine holds freed memory (up to 256 MB): RSS is not the program's.
  (void)short_kb;
  (void)long_kb;
#else
  EXPECT_LE(long_kb, short_kb + 1024) << "peak RSS " << short_kb << " kB at 3.1e4 s, " << long_kb << " kB at 1e5 s";
#endif
  const nlohmann::json c = nlohmann::json::parse(Read(long_out / "summary.json"))["controllers"][0];
  EXPECT_EQ(c["reference_impact_count"], 33333);
  EXPECT_EQ(c["reference_impacts"].size(), 10000u);
  EXPECT_EQ(c["omitted"]["reference_impacts"], 23333);
  EXPECT_EQ(c["omitted"]["impact_mismatch"], 23333);
  EXPECT_EQ(c["list_cap"], 10000);
  EXPECT_EQ(c["missed_impacts"], 0);
  // Every grid row is in the CSV: 10^5 + 1 of them, plus two per jump, plus the header.
  std::ifstream csv(long_out / "dissipative.csv");
  long lines = 0;
  for (std::string line; std::getline(csv, line);) ++lines;
  EXPECT_EQ(lines, 1 + 100001 + 2 * (33333 + c["plant_impact_count"].get<long>()));
  std::ifstream events(long_out / "dissipative.events.csv");
  long impacts = 0;
  for (std::string line; std::getline(events, line);) impacts += line.find(",impact,") != std::string::npos;
  EXPECT_GE(impacts, 33333);
  fs::remove_all(short_out);
  fs::remove_all(long_out);
}

// SIGINT (and SIGTERM) in the middle of a long run: the arc so far is written with status
// interrupted, the laws after it are listed as not run, exit 130 (143), and a progress line
// was printed on the way (stderr is not a terminal here: one line per --progress-interval).
TEST(CompareCommand, SignalStopsCleanlyAndWritesTheArcSoFar) {
  for (const int signal : {SIGINT, SIGTERM}) {
    const fs::path out = Temp("interrupted");
    const fs::path log = Temp("interrupted_log");
    fs::remove(log);  // the previous signal's log must not count as this run's progress
    Child c = Spawn("compare --reference analytic --controllers dissipative,pd --t-end 1e6 --dt 0.1 "
                    "--progress-interval 0.2 --out " + out.string(), log);
    // The signal once a progress line is out (a run reports after 2 s of wall time; under the
    // sanitizers and a loaded machine the process may need seconds more to get there).
    for (int i = 0; i < 600 && Read(log).find("simulated s/s, ETA ") == std::string::npos; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    ::kill(c.pid, signal);
    Wait(&c);
    const std::string output = Read(log);
    EXPECT_EQ(c.code, 128 + signal) << output;
    EXPECT_NE(output.find(signal == SIGINT ? "interrupted by SIGINT" : "interrupted by SIGTERM"),
              std::string::npos) << output;
    EXPECT_NE(output.find("compare: law 1/2 'dissipative': t = "), std::string::npos) << output;
    EXPECT_NE(output.find("simulated s/s, ETA "), std::string::npos) << output;
    const nlohmann::json summary = nlohmann::json::parse(Read(out / "summary.json"));
    ASSERT_EQ(summary["controllers"].size(), 1u);
    const nlohmann::json& run = summary["controllers"][0];
    EXPECT_EQ(run["status"], "interrupted");
    const double end = run["end_time"].get<double>();
    EXPECT_GT(end, 0.0);
    EXPECT_LT(end, 1e6);
    EXPECT_EQ(summary["not_run"], nlohmann::json::array({"pd"}));
    // The CSV ends with the row at the end time; the figures' scripts are there, not rendered.
    std::ifstream csv(out / "dissipative.csv");
    std::string line, last;
    while (std::getline(csv, line)) last = line;
    EXPECT_DOUBLE_EQ(std::stod(last.substr(0, last.find(','))), end);
    EXPECT_TRUE(fs::exists(out / "fig2.gp"));
    EXPECT_FALSE(fs::exists(out / "fig2.png"));
    fs::remove_all(out);
  }
}

// A comparison whose CSVs cannot fit in the free space is refused before running (exit 4),
// naming --dt: on /dev/shm (tmpfs, here 24 GB), a horizon whose three CSVs need 1.1 times the
// free space at 100 bytes per row.
TEST(CompareCommand, RefusesARunWhoseCsvCannotFit) {
  struct statvfs st {};
  if (::statvfs("/dev/shm", &st) != 0) GTEST_SKIP() << "no /dev/shm";
  const double free_bytes = static_cast<double>(st.f_bavail) * static_cast<double>(st.f_frsize);
  const double rows = 1.1 * free_bytes / (100.0 * 3);
  if (rows > 9.9e7) GTEST_SKIP() << "/dev/shm is too large to fill within the 1e8-row limit";
  const fs::path out = fs::path("/dev/shm") / ("hytrack_cli_test_" + std::to_string(::getpid()) + "_full");
  char t_end[32];
  std::snprintf(t_end, sizeof t_end, "%.0f", rows * 0.01);
  const CliRun r = Hytrack(std::string("compare --no-plots --t-end ") + t_end + " --out " + out.string());
  EXPECT_EQ(r.code, 4) << r.output;
  EXPECT_NE(r.output.find("MB free: use a larger --dt (solver.output_dt), --dt 0"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("controller "), std::string::npos) << r.output;  // nothing ran
  EXPECT_FALSE(fs::exists(out));
}

// Runs `hytrack ARGS`, sends `signal` after `after_ms`, waits: its exit code and output.
CliRun SignalledRun(const std::string& args, const std::string& name, int after_ms, int signal) {
  const fs::path log = Temp(name + "_log");
  Child c = Spawn(args, log);
  std::this_thread::sleep_for(std::chrono::milliseconds(after_ms));
  ::kill(c.pid, signal);
  Wait(&c);
  return CliRun{c.code, Read(log)};
}

// The lines of a CSV file.
std::vector<std::string> Lines(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// A sweep stopped by a signal keeps the points delivered so far, complete (one row per law)
// and in grid order, and exits 128 + the signal.
TEST(SweepCommand, SignalKeepsTheCompletePointsSoFar) {
  const fs::path out = Temp("sweep_interrupted");
  const CliRun r = SignalledRun("sweep --x1 0:5:40 --x2 -5:15:40 --set t_end=300:300:1 --no-plots -j 2 --out " +
                                    out.string(), "sweep_interrupted", 2000, SIGTERM);
  ASSERT_EQ(r.code, 128 + SIGTERM) << r.output;
  EXPECT_NE(r.output.find("hytrack sweep: interrupted by SIGTERM after "), std::string::npos) << r.output;
  const std::vector<std::string> lines = Lines(out / "sweep.csv");
  ASSERT_GT(lines.size(), 1u);
  EXPECT_LT(lines.size(), 1u + 3u * 1600u);
  EXPECT_EQ((lines.size() - 1) % 3, 0u);  // whole points: pd, ideal, dissipative
  EXPECT_NE(lines.back().find(",dissipative,"), std::string::npos) << lines.back();
  EXPECT_EQ(lines[1].rfind("0,-5,300,pd,", 0), 0u) << lines[1];  // from the first point on
  // The journal stays for --resume, and a new sweep into the same directory is refused.
  EXPECT_NE(r.output.find("`--resume` with the same arguments runs the other"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(fs::path(out.string() + ".journal") / "definition.yaml"));
  const CliRun again = Hytrack("sweep --x1 0:5:40 --x2 -5:15:40 --set t_end=300:300:1 --no-plots -j 2 --out " + out.string());
  EXPECT_EQ(again.code, 2) << again.output;
  EXPECT_NE(again.output.find("holds an unfinished sweep"), std::string::npos) << again.output;
  fs::remove_all(out);
  fs::remove_all(out.string() + ".journal");
}

// The same for an n-DOF sweep: the arm's rows so far, from the first grid point on, in order.
TEST(SweepCommand, SignalKeepsTheNDofPointsSoFar) {
  const fs::path out = Temp("arm_sweep_interrupted");
  const CliRun r = SignalledRun("sweep --scenario " + std::string(HYTRACK_SOURCE_DIR) +
                                    "/examples/scenarios/arm-floor.yaml --controllers pd --set x0.q.0=0.45:0.75:40 --set x0.q.1=-1.35:-1.05:40 "
                                    "--set t_end=200:200:1 --no-plots -j 2 --out " + out.string(),
                                "arm_sweep_interrupted", 1500, SIGTERM);
  ASSERT_EQ(r.code, 128 + SIGTERM) << r.output;
  EXPECT_NE(r.output.find("hytrack sweep: interrupted by SIGTERM after "), std::string::npos) << r.output;
  const std::vector<std::string> lines = Lines(out / "sweep.csv");
  ASSERT_GT(lines.size(), 1u);
  EXPECT_LT(lines.size(), 1u + 1600u);
  EXPECT_EQ(lines[1].rfind("0.45,-1.35,200,pd,", 0), 0u) << lines[1];
  for (std::size_t k = 1; k < lines.size(); ++k) {
    EXPECT_NE(lines[k].find(",pd,"), std::string::npos) << k;  // whole rows
  }
  fs::remove_all(out);
  fs::remove_all(out.string() + ".journal");
}

// An n-DOF run streams its rows to pd.csv (memory does not grow with the horizon) and stops
// cleanly on SIGINT: the arc up to there is written, summary.json says interrupted, exit 130.
TEST(SimulateCommand, NDofRunStopsCleanlyOnSigint) {
  const fs::path out = Temp("arm_interrupted");
  const CliRun r = SignalledRun("simulate " + std::string(HYTRACK_SOURCE_DIR) +
                                    "/examples/scenarios/arm-floor.yaml --set t_end=100000 --no-plots --out " + out.string(),
                                "arm_interrupted", 1500, SIGINT);
  ASSERT_EQ(r.code, 128 + SIGINT) << r.output;
  EXPECT_NE(r.output.find("interrupted by SIGINT at t = "), std::string::npos) << r.output;
  const nlohmann::json run = nlohmann::json::parse(Read(out / "summary.json"))["controllers"][0];
  EXPECT_EQ(run["status"], "interrupted");
  const double end = run["end_time"].get<double>();
  EXPECT_GT(end, 1.0);
  EXPECT_LT(end, 100000.0);
  const std::string last = Lines(out / "pd.csv").back();
  EXPECT_NEAR(std::stod(last.substr(0, last.find(','))), end, 1e-9 * end) << last;
  fs::remove_all(out);
}

}  // namespace
}  // namespace hytrack
