// The 1-DOF outputs stay as they are: every case of test/golden/cases.txt is run again and its
// CSVs and summary.json are compared with the files scripts/record-golden.sh recorded (last
// re-recorded on purpose when the two loops became one simulator: what moved and why is in
// test/golden/cases.txt): every status, count, mode, event kind and word identical, every
// number within 1e-9 relative. These are regression files, not an oracle: what the numbers
// should be is tested against closed forms and Theorem 2 elsewhere (simulator_test.cc,
// theorem_two_test.cc, sliding_test.cc); here only "the same as before" is checked.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_helpers.h"

namespace hytrack::cli_test {
namespace {

struct GoldenCase {
  std::string name;
  std::string args;
};

// For ctest's listing: the case's name and command, not its bytes.
void PrintTo(const GoldenCase& c, std::ostream* os) { *os << c.name << ": hytrack " << c.args; }

fs::path GoldenDir() { return fs::path(HYTRACK_SOURCE_DIR) / "test" / "golden"; }

std::vector<GoldenCase> ReadCases() {
  std::vector<GoldenCase> cases;
  std::ifstream in(GoldenDir() / "cases.txt");
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const std::size_t space = line.find(' ');
    cases.push_back({line.substr(0, space), line.substr(space + 1)});
  }
  return cases;
}

// Numbers that are zero up to rounding (an apex's r2 = -6.7e-16) are compared absolutely.
constexpr double kRelative = 1e-9;
constexpr double kAbsolute = 1e-12;

bool SameNumber(double a, double b) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  if (std::isinf(a) || std::isinf(b)) return a == b;
  return std::abs(a - b) <= std::max(kAbsolute, kRelative * std::max(std::abs(a), std::abs(b)));
}

bool ParseNumber(const std::string& s, double* value) {
  if (s.empty()) return false;
  char* end = nullptr;
  *value = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size();
}

std::vector<std::vector<std::string>> ReadCsv(const fs::path& p) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(p);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream s(line);
    std::string cell;
    while (std::getline(s, cell, ',')) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    rows.push_back(cells);
  }
  return rows;
}

// Up to this many differences of one file are reported.
constexpr int kMaxReported = 10;

void CompareCsv(const fs::path& golden, const fs::path& now, int* differences) {
  const auto a = ReadCsv(golden);
  const auto b = ReadCsv(now);
  ASSERT_EQ(a.size(), b.size()) << golden << ": rows";
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].size(), b[i].size()) << golden << " row " << i << ": cells";
    for (std::size_t j = 0; j < a[i].size(); ++j) {
      double x, y;
      const bool same = ParseNumber(a[i][j], &x) && ParseNumber(b[i][j], &y)
                            ? SameNumber(x, y)
                            : a[i][j] == b[i][j];
      if (!same && ++*differences <= kMaxReported) {
        ADD_FAILURE() << golden.filename() << " row " << i << " column '" << a[0][j]
                      << "': recorded " << a[i][j] << ", now " << b[i][j];
      }
    }
  }
}

void CompareJson(const nlohmann::json& a, const nlohmann::json& b, const std::string& where,
                 int* differences) {
  auto differ = [&](const std::string& what) {
    if (++*differences <= kMaxReported) ADD_FAILURE() << where << ": " << what;
  };
  if (a.is_number() && b.is_number()) {
    if (!SameNumber(a.get<double>(), b.get<double>())) {
      differ("recorded " + a.dump() + ", now " + b.dump());
    }
    return;
  }
  if (a.type() != b.type()) return differ("recorded " + a.dump() + ", now " + b.dump());
  if (a.is_object()) {
    for (auto it = a.begin(); it != a.end(); ++it) {
      if (it.key() == "wall_seconds") continue;  // a clock, not a result
      // The work of finding the events, not their outcome (the throughput work evaluates
      // root functions less often for the same events): counted, not compared. The steps and
      // restarts, which are the integration's own decisions, are compared.
      if (where.size() >= 6 && where.compare(where.size() - 6, 6, ".stats") == 0 &&
          (it.key() == "root_evals" || it.key() == "rhs_evals")) {
        continue;
      }
      if (!b.contains(it.key())) {
        differ("key '" + it.key() + "' is gone");
        continue;
      }
      CompareJson(it.value(), b.at(it.key()), where + "." + it.key(), differences);
    }
    for (auto it = b.begin(); it != b.end(); ++it) {
      if (!a.contains(it.key())) differ("new key '" + it.key() + "'");
    }
  } else if (a.is_array()) {
    if (a.size() != b.size()) {
      return differ("recorded " + std::to_string(a.size()) + " entries, now " +
                    std::to_string(b.size()));
    }
    for (std::size_t i = 0; i < a.size(); ++i) {
      CompareJson(a[i], b[i], where + "[" + std::to_string(i) + "]", differences);
    }
  } else if (a != b) {
    differ("recorded " + a.dump() + ", now " + b.dump());
  }
}

class GoldenOutput : public ::testing::TestWithParam<GoldenCase> {};

TEST_P(GoldenOutput, EqualsTheRecordedFiles) {
  const GoldenCase& c = GetParam();
  const fs::path out = Temp("golden_" + c.name);
  const CliRun run = Hytrack(c.args + " --out " + out.string());
  ASSERT_EQ(run.code, 0) << c.args << "\n" << run.output;
  int files = 0;
  for (const auto& entry : fs::directory_iterator(GoldenDir() / c.name)) {
    const fs::path golden = entry.path();
    const fs::path now = out / golden.filename();
    ASSERT_TRUE(fs::exists(now)) << now << " was not written";
    int differences = 0;
    if (golden.extension() == ".json") {
      std::ifstream a(golden), b(now);
      CompareJson(nlohmann::json::parse(a), nlohmann::json::parse(b), golden.filename().string(),
                  &differences);
    } else {
      CompareCsv(golden, now, &differences);
    }
    EXPECT_EQ(differences, 0) << golden.filename() << " (" << c.args << ")";
    ++files;
  }
  EXPECT_GT(files, 0) << "nothing recorded for " << c.name;
  fs::remove_all(out);
}

INSTANTIATE_TEST_SUITE_P(OneDof, GoldenOutput, ::testing::ValuesIn(ReadCases()),
                         [](const ::testing::TestParamInfo<GoldenCase>& info) {
                           return info.param.name;
                         });

}  // namespace
}  // namespace hytrack::cli_test
