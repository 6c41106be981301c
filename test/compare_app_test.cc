// `hytrack compare` on its embedded default: the JSON says what the theory predicts and the CSV
// rows agree with summary.json.

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct CompareOutput {
  int exit_code = -1;
  fs::path dir;
  json summary;
};

const CompareOutput& DefaultRun() {
  static const CompareOutput out = [] {
    CompareOutput o;
    o.dir = fs::temp_directory_path() / ("hytrack_compare_test_" + std::to_string(::getpid()));
    fs::remove_all(o.dir);
    const std::string cmd = std::string(HYTRACK_CLI) + " compare --out " + o.dir.string() +
                            " --no-plots > " + (o.dir.string() + ".log") + " 2>&1";
    o.exit_code = WEXITSTATUS(std::system(cmd.c_str()));
    std::ifstream in(o.dir / "summary.json");
    if (in) in >> o.summary;
    return o;
  }();
  return out;
}

const json& Controller(const std::string& name) {
  for (const json& c : DefaultRun().summary["controllers"]) {
    if (c["name"] == name) return c;
  }
  static const json none;
  return none;
}

TEST(CompareApp, RunsOnItsDefaultAndWritesTheSchema) {
  const CompareOutput& out = DefaultRun();
  ASSERT_EQ(out.exit_code, 0);
  const json& s = out.summary;
  ASSERT_TRUE(s.contains("scenario"));
  EXPECT_EQ(s["scenario"]["bouncing_ball"]["epsilon"], 0.5);
  EXPECT_EQ(s["schema_version"], 2);
  EXPECT_EQ(s["scenario"]["x0"]["q"], json::array({2.0}));
  EXPECT_EQ(s["scenario"]["x0"]["v"], json::array({10.0}));
  ASSERT_EQ(s["controllers"].size(), 3u);
  for (const json& c : s["controllers"]) {
    for (const char* key : {"name", "status", "reference_impacts", "plant_impacts", "contact",
                            "d_eps_final", "lyapunov", "impact_mismatch", "stats", "verdict"}) {
      EXPECT_TRUE(c.contains(key)) << c["name"] << " lacks " << key;
    }
    EXPECT_EQ(c["status"], "reached_end");
    EXPECT_EQ(c["impact_mismatch"].size(), c["reference_impacts"].size());
    for (const char* key : {"steps", "rhs_evals", "root_evals", "restarts", "wall_seconds"}) {
      EXPECT_TRUE(c["stats"].contains(key));
    }
  }
  for (const char* f : {"pd.csv", "ideal.csv", "dissipative.csv", "fig2.gp", "fig3.gp",
                        "d_eps_all.gp", "impact_times.gp"}) {
    EXPECT_TRUE(fs::exists(out.dir / f)) << f;
  }
}

// Theorem 2: law (12) converges in d_ε and its V never rises (beyond solver noise); PD sticks
// forever (derivation in theorem_two_test.cc) and does not converge.
TEST(CompareApp, QualitativeOutcomeMatchesTheTheory) {
  const json& dissipative = Controller("dissipative");
  EXPECT_TRUE(dissipative["converged"].get<bool>());
  EXPECT_LT(dissipative["d_eps_final"].get<double>(), 1e-3 * dissipative["d_eps_initial"].get<double>());
  EXPECT_LT(dissipative["lyapunov"]["max_rise"]["flow"].get<double>(), 1e-8);
  EXPECT_LT(dissipative["lyapunov"]["max_rise"]["jump"].get<double>(), 1e-8);
  EXPECT_EQ(dissipative["contact"]["count"], 0);
  EXPECT_EQ(dissipative["verdict"], "converged");
  const json& pd = Controller("pd");
  EXPECT_FALSE(pd["converged"].get<bool>());
  EXPECT_EQ(pd["verdict"], "stuck");
  ASSERT_EQ(pd["contact"]["intervals"].size(), 1u);
  EXPECT_TRUE(pd["contact"]["intervals"][0]["end"].is_null());
  EXPECT_TRUE(pd["contact"]["at_end"].get<bool>());
  EXPECT_GT(Controller("ideal")["lyapunov"]["max_rise"]["flow"].get<double>(), 1e-2);
}

std::vector<std::vector<double>> ReadCsv(const fs::path& path, std::string* header) {
  std::ifstream in(path);
  std::getline(in, *header);
  std::vector<std::vector<double>> rows;
  for (std::string line; std::getline(in, line);) {
    std::vector<double> row;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

// Grid rows at t = k·dt for every k, and for each impact in summary.json one row before and one
// after it at the impact time, with the jump counters stepping by one.
TEST(CompareApp, CsvRowsAgreeWithSummary) {
  for (const std::string name : {"pd", "ideal", "dissipative"}) {
    std::string header;
    const auto rows = ReadCsv(DefaultRun().dir / (name + ".csv"), &header);
    EXPECT_EQ(header, "t,j_r,j_x,r_q1,r_v1,q1,v1,u1,lambda,g_N,contact,mode,e_euclid,d_eps,V");
    const json& c = Controller(name);
    std::map<long, int> grid;
    int jumps_r = 0, jumps_x = 0;
    for (size_t i = 0; i < rows.size(); ++i) {
      ASSERT_EQ(rows[i].size(), 15u);
      const double t = rows[i][0];
      const double k = std::round(t / 0.01);
      if (std::abs(t - 0.01 * k) < 1e-12) ++grid[static_cast<long>(k)];
      if (i + 1 < rows.size() && rows[i + 1][0] == t) {
        jumps_r += static_cast<int>(rows[i + 1][1] - rows[i][1]);
        jumps_x += static_cast<int>(rows[i + 1][2] - rows[i][2]);
      }
    }
    for (long k = 0; k <= 3000; ++k) EXPECT_GE(grid[k], 1) << name << " misses grid point " << k;
    // The jump counters count every impact; the lists leave out those at the horizon.
    const int horizon_r = c["impacts_at_horizon"]["reference"].get<int>();
    const int horizon_x = c["impacts_at_horizon"]["plant"].get<int>();
    EXPECT_EQ(jumps_r, static_cast<int>(c["reference_impacts"].size()) + horizon_r) << name;
    EXPECT_EQ(jumps_x, static_cast<int>(c["plant_impacts"].size()) + horizon_x) << name;
    EXPECT_EQ(rows.back()[1], c["reference_impacts"].size() + horizon_r);
    EXPECT_EQ(rows.back()[2], c["plant_impacts"].size() + horizon_x);
    EXPECT_NEAR(rows.back()[13], c["d_eps_final"].get<double>(), 1e-12);
  }
}

TEST(CompareApp, BadInputIsRejectedWithFieldValueAndRule) {
  const fs::path dir = fs::temp_directory_path() / ("hytrack_bad_" + std::to_string(::getpid()));
  const std::string log = dir.string() + ".log";
  const std::string cmd = std::string(HYTRACK_CLI) + " compare --no-plots --out " + dir.string() +
                          " --t-end -1 > " + log + " 2>&1";
  EXPECT_EQ(WEXITSTATUS(std::system(cmd.c_str())), 2);
  std::ifstream in(log);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("--t-end = -1"), std::string::npos) << text;  // the option the user wrote
  EXPECT_NE(text.find("t_end > t0"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(dir / "summary.json"));
}

}  // namespace
