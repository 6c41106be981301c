// The command line beyond `compare`'s default: simulate, check, sweep, the Theorem 2 gate,
// staged output directories and the exit codes of bad input.

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include "cli_helpers.h"
#include <nlohmann/json.hpp>

namespace hytrack {
namespace {

namespace fs = std::filesystem;
const std::string kExamples = std::string(HYTRACK_SOURCE_DIR) + "/examples/scenarios/";

using cli_test::CliRun;
using cli_test::Hytrack;
using cli_test::Read;
using cli_test::Temp;

fs::path WriteScenario(const std::string& name, const std::string& text) {
  const fs::path p = Temp(name + ".yaml");
  std::ofstream(p) << text;
  return p;
}

TEST(SimulateCommand, WritesWhatCompareWrites) {
  const fs::path out = Temp("simulate");
  const CliRun r = Hytrack("simulate " + kExamples + "impact-oscillator.yaml --no-plots --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json summary = nlohmann::json::parse(Read(out / "summary.json"));
  ASSERT_EQ(summary["controllers"].size(), 2u);
  EXPECT_EQ(summary["controllers"][1]["name"], "dissipative");
  EXPECT_TRUE(fs::exists(out / "pd.csv"));
  EXPECT_TRUE(fs::exists(out / "dissipative.csv"));
  EXPECT_TRUE(fs::exists(out / "fig3.gp"));
  fs::remove_all(out);
}

TEST(SimulateCommand, BadScenarioExitsTwoWithKeyValueRuleAndLine) {
  const fs::path f = WriteScenario("bad", "plant:\n  restitution: 1.5\n");
  const CliRun r = Hytrack("simulate " + f.string() + " --out " + Temp("never").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find(f.string() + ":2: plant.restitution = 1.5. Violated constraint: 0 < restitution <= 1."),
            std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(Temp("never")));
}

// A run that ends early exits 3 and still writes its arc and a summary that says why. With
// max_events = 3 the fourth event ends the run; the reference (15) alone impacts at t = 3, 6, 9,
// 12, so that happens by t = 12, and the CSV holds the 0.01 s grid up to there.
TEST(CompareCommand, RunEndingEarlyExitsThreeAndWritesTheArc) {
  const fs::path out = Temp("early");
  const CliRun r = Hytrack("compare --set solver.max_events=3 --controllers dissipative --no-plots --out " + out.string());
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("dissipative ended early: more than SimulatorOptions::max_events = 3"),
            std::string::npos) << r.output;
  const nlohmann::json summary = nlohmann::json::parse(Read(out / "summary.json"));
  EXPECT_EQ(summary["controllers"][0]["status"], "event_limit");
  const double end = summary["controllers"][0]["end_time"].get<double>();
  EXPECT_GT(end, 0.0);
  EXPECT_LE(end, 12.0 + 1e-6);
  std::istringstream csv(Read(out / "dissipative.csv"));
  int grid_rows = -1;  // the header
  double last_t = -1.0;
  for (std::string line; std::getline(csv, line);) {
    ++grid_rows;
    if (grid_rows > 0) last_t = std::stod(line.substr(0, line.find(',')));
  }
  EXPECT_GE(grid_rows, static_cast<int>(end / 0.01));
  EXPECT_DOUBLE_EQ(last_t, end);
  fs::remove_all(out);
}

TEST(CompareCommand, NonFiniteOptionsExitTwo) {
  for (const char* bad : {"--t-end nan", "--t-end inf", "--dt -1", "--dt nan", "--rtol inf", "--atol -1", "--method rk4",
                          "--reference spline", "--controllers lqr"}) {
    const CliRun r = Hytrack(std::string("compare --no-plots --out ") + Temp("never").string() + " " + bad);
    EXPECT_EQ(r.code, 2) << bad << "\n" << r.output;
    EXPECT_NE(r.output.find("Violated constraint"), std::string::npos) << bad << "\n" << r.output;
  }
  EXPECT_FALSE(fs::exists(Temp("never")));
}

// Numbers in messages read back as written (round-trip format), not as "%f" would print them.
TEST(CompareCommand, MessagesPrintValuesAsWritten) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--rtol 1e-300", "rtol = 1e-300"},
      {"--t-end -0.123456789012345", "--t-end = -0.123456789012345"},
      {"--set implementation.sample_period=0.1 --set implementation.delay=0.30000000000000004",
       "delay = 0.30000000000000004"}};
  for (const auto& [args, expected] : cases) {
    const CliRun r = Hytrack("compare --no-plots --out " + Temp("never").string() + " " + args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(expected), std::string::npos) << args << "\n" << r.output;
  }
  EXPECT_FALSE(fs::exists(Temp("never")));
}

// A horizon whose grid would not fit is refused before anything runs (the 1e9 typo).
TEST(CompareCommand, ImpossibleGridIsRefusedBeforeRunning) {
  const CliRun r = Hytrack("compare --no-plots --t-end 1e9 --controllers dissipative --out " + Temp("never").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("--t-end = 1000000000"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("solver.output_dt = 0.01"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--dt 0"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(Temp("never")));
}

// --method affine: the exact flow gives the integrated reference's impacts at 3k (15) to
// rounding; a model it does not cover is refused before anything runs or is written.
TEST(CompareCommand, MethodAffine) {
  const fs::path out = Temp("compare_affine");
  const CliRun r = Hytrack("compare --method affine --controllers dissipative --no-plots --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json summary = nlohmann::json::parse(Read(out / "summary.json"));
  EXPECT_EQ(summary["scenario"]["solver"]["method"], "affine");
  EXPECT_LT(summary["controllers"][0]["reference_impact_drift"].get<double>(), 1e-13);
  EXPECT_TRUE(summary["controllers"][0]["converged"].get<bool>());
  fs::remove_all(out);
  const CliRun refused = Hytrack("compare --method affine --reference analytic --no-plots --out " + out.string());
  EXPECT_EQ(refused.code, 2) << refused.output;
  EXPECT_NE(refused.output.find("--method = affine. Violated constraint"), std::string::npos) << refused.output;
  EXPECT_FALSE(fs::exists(out));
}

// A 3 s run has one reference impact and no matched pair: every figure still renders (the
// impact-time panels get the horizon as x range and the empty log panel a fixed range).
TEST(CompareCommand, FiguresRenderForAShortRunWithoutImpactPairs) {
  if (std::system("command -v gnuplot > /dev/null 2>&1") != 0) GTEST_SKIP() << "no gnuplot";
  const fs::path out = Temp("compare_short");
  const CliRun r = Hytrack("compare --t-end 3 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(r.output.find("gnuplot failed"), std::string::npos) << r.output;
  for (const char* figure : {"fig2.png", "fig3.png", "d_eps_all.png", "impact_times.png"}) {
    EXPECT_TRUE(fs::exists(out / figure)) << figure;
  }
  fs::remove_all(out);
}

// Every figure of an n-DOF comparison renders: its labels carry the model's units (rad for
// the arm's joints), and no label breaks gnuplot's quoting.
TEST(CompareCommand, FiguresRenderForAnNDofModel) {
  if (std::system("command -v gnuplot > /dev/null 2>&1") != 0) GTEST_SKIP() << "no gnuplot";
  const fs::path out = Temp("compare_arm_figures");
  const CliRun r = Hytrack("simulate " + kExamples + "arm-floor.yaml --t-end 1 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(r.output.find("gnuplot failed"), std::string::npos) << r.output;
  for (const char* figure : {"joints", "gap", "errors", "d_eps_all", "lyapunov", "impact_times", "phase_plane"}) {
    EXPECT_TRUE(fs::exists(out / (std::string(figure) + ".png"))) << figure;
  }
  EXPECT_NE(Read(out / "d_eps_all.gp").find("(rad and rad/s)"), std::string::npos);
  fs::remove_all(out);
}

// Every figure of every example scenario renders (a unit or label that gnuplot cannot read, as a
// quote inside a quoted label, fails here).
TEST(CompareCommand, EveryExampleScenarioRendersEveryFigure) {
  if (std::system("command -v gnuplot > /dev/null 2>&1") != 0) GTEST_SKIP() << "no gnuplot";
  for (const auto& entry : fs::directory_iterator(kExamples)) {
    if (entry.path().extension() != ".yaml") continue;
    const fs::path out = Temp("figures_" + entry.path().stem().string());
    const CliRun r = Hytrack("simulate " + entry.path().string() + " --t-end 1 --out " + out.string());
    ASSERT_EQ(r.code, 0) << entry.path() << "\n" << r.output;
    EXPECT_EQ(r.output.find("gnuplot failed"), std::string::npos) << entry.path() << "\n" << r.output;
    for (const auto& script : fs::directory_iterator(out)) {
      if (script.path().extension() != ".gp") continue;
      fs::path png = script.path();
      png.replace_extension(".png");
      EXPECT_TRUE(fs::exists(png)) << png;
    }
    fs::remove_all(out);
  }
}

// An unnamed file is named by its stem; --set takes YAML values with colons (a list of laws
// with options) and refuses only a range LO:HI:N, which belongs to the sweep.
TEST(CompareCommand, NamesAFileByItsStemAndTakesYamlWithColons) {
  const fs::path scenario = WriteScenario("stem_named", "t_end: 3\n");
  const fs::path out = Temp("compare_stem");
  const CliRun r = Hytrack("compare --scenario " + scenario.string() +
                           " --set 'controllers=[pd, {name: dissipative, kp: 0.3, P: synthesize}]' --no-plots --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json summary = nlohmann::json::parse(Read(out / "summary.json"));
  EXPECT_EQ(summary["scenario"]["name"], scenario.stem().string());
  ASSERT_EQ(summary["controllers"].size(), 2u);
  EXPECT_EQ(summary["scenario"]["controllers"][1]["kp"][0][0], 0.3);
  const CliRun range = Hytrack("compare --set gains.kp=0.1:0.5:3 --no-plots --out " + out.string());
  EXPECT_EQ(range.code, 2);
  EXPECT_NE(range.output.find("ranges LO:HI:N belong to `hytrack sweep`"), std::string::npos) << range.output;
  fs::remove_all(out);
}

// `keys` lists what the reader accepts for the file's form, with the defaults it uses.
TEST(KeysCommand, ListsTheKeysOfEachFormWithTheirDefaults) {
  const CliRun plant = Hytrack("keys");
  ASSERT_EQ(plant.code, 0) << plant.output;
  for (const char* line : {"solver.rtol                   1e-10", "gains.kp                      0.2", "plant.restitution             0.5",
                           "controllers                   [pd, ideal, dissipative]"}) {
    EXPECT_NE(plant.output.find(line), std::string::npos) << line << "\n" << plant.output;
  }
  EXPECT_EQ(plant.output.find("model.type"), std::string::npos);
  const CliRun arm = Hytrack("keys " + kExamples + "arm-floor.yaml");
  ASSERT_EQ(arm.code, 0) << arm.output;
  for (const char* key : {"model.l1", "model.lc2", "reference.q_impact", "x0.q", "gains.kp"}) {
    EXPECT_NE(arm.output.find(std::string("\n") + key + " "), std::string::npos) << key << "\n" << arm.output;
  }
  EXPECT_EQ(arm.output.find("plant.restitution"), std::string::npos);
  const CliRun bad = Hytrack("keys --set plant.restitution=2");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.output.find("plant.restitution = 2"), std::string::npos) << bad.output;
}

TEST(CompareCommand, TakesAScenarioFile) {
  const fs::path out = Temp("compare_scenario");
  const CliRun r = Hytrack("compare --scenario " + kExamples + "impact-oscillator.yaml --controllers dissipative --t-end 10 --no-plots --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json summary = nlohmann::json::parse(Read(out / "summary.json"));
  EXPECT_EQ(summary["controllers"].size(), 1u);
  EXPECT_EQ(summary["scenario"]["t_end"], 10.0);
  fs::remove_all(out);
}

TEST(TheoremTwoGate, ViolatedLmiIsAnErrorUnlessAllowed) {
  // P = I does not satisfy (13) for k_p = 0.2, k_d = 0.4: PA + AᵀP = [[0, 0.8], [0.8, -0.8]].
  const fs::path f = WriteScenario("lmi", "t_end: 3\ngains: {P: [[1, 0], [0, 1]]}\ncontrollers: [dissipative]\n");
  const CliRun refused = Hytrack("simulate " + f.string() + " --no-plots --out " + Temp("lmi").string());
  EXPECT_EQ(refused.code, 2);
  EXPECT_NE(refused.output.find("error: law 'dissipative'"), std::string::npos) << refused.output;
  EXPECT_NE(refused.output.find("LMI (13)"), std::string::npos) << refused.output;
  EXPECT_NE(refused.output.find("--allow-unverified"), std::string::npos) << refused.output;
  const CliRun allowed = Hytrack("simulate " + f.string() + " --allow-unverified --no-plots --out " + Temp("lmi").string());
  EXPECT_EQ(allowed.code, 0) << allowed.output;
  EXPECT_NE(allowed.output.find("warning: law 'dissipative'"), std::string::npos) << allowed.output;
  fs::remove_all(Temp("lmi"));
}

TEST(CheckCommand, ReportsEachConditionAndExitsByTheResult) {
  const CliRun ok = Hytrack("check " + kExamples + "impact-oscillator.yaml");
  EXPECT_EQ(ok.code, 0) << ok.output;
  EXPECT_NE(ok.output.find("ok   lambda_max(A'P + PA) = -0.5 (< 0: (13)"), std::string::npos) << ok.output;
  EXPECT_NE(ok.output.find("[holds] Theorem 2's conditions on P and the gains: proven for this model"), std::string::npos)
      << ok.output;
  EXPECT_NE(ok.output.find("[holds] non-Zeno"), std::string::npos) << ok.output;
  EXPECT_NE(ok.output.find("All conditions hold."), std::string::npos) << ok.output;
  // The paper's default includes the ideal law, whose ε = 1 is not the plant's.
  const CliRun paper = Hytrack("check");
  EXPECT_EQ(paper.code, 1) << paper.output;
  EXPECT_NE(paper.output.find("ideal: law's eps equals the plant's"), std::string::npos) << paper.output;
  EXPECT_NE(paper.output.find("guaranteed decay V' <= -0.11715728752538097 V"), std::string::npos) << paper.output;
  const fs::path f = WriteScenario("check_lmi", "gains: {P: [[1, 0], [0, 1]]}\ncontrollers: [dissipative]\n");
  const CliRun lmi = Hytrack("check " + f.string());
  EXPECT_EQ(lmi.code, 1);
  EXPECT_NE(lmi.output.find("FAIL lambda_max(A'P + PA)"), std::string::npos) << lmi.output;
  EXPECT_NE(lmi.output.find("[FAILS] Theorem 2's conditions on P and the gains"), std::string::npos) << lmi.output;
  EXPECT_EQ(Hytrack("check --set plant.restitution=2").code, 2);
  // A reference without feedforward is a bouncing ball whose impacts accumulate at
  // t∞ = √(2h/G)·(1 + 2ε/(1 − ε)) = √0.2·3 = 1.342 s: Assumption 1 fails.
  const fs::path zeno = WriteScenario("zeno", "reference:\n  feedforward: {type: zero}\n  r0: [1, 0]\nt_end: 10\ncontrollers: [dissipative]\n");
  const CliRun z = Hytrack("check " + zeno.string());
  EXPECT_EQ(z.code, 1) << z.output;
  EXPECT_NE(z.output.find("[FAILS] non-Zeno"), std::string::npos) << z.output;
  EXPECT_NE(z.output.find("reference: non-Zeno"), std::string::npos) << z.output;
}

// --method affine replaces the scenario's method: the same rows as a file that says so, the same
// classification as CVODE Adams on these points; refused (exit 2) for a model it does not cover.
TEST(SweepCommand, MethodOverride) {
  const fs::path a = Temp("sweep_affine_flag"), b = Temp("sweep_affine_file"), c = Temp("sweep_adams");
  const std::string grid = " --x1 0.5:4:3 --x2 -1:10:4 --no-plots -j 2 --out ";
  ASSERT_EQ(Hytrack("sweep --method affine" + grid + a.string()).code, 0);
  const fs::path file = WriteScenario("affine", "solver:\n  method: affine\n");
  ASSERT_EQ(Hytrack("sweep --scenario " + file.string() + grid + b.string()).code, 0);
  ASSERT_EQ(Hytrack("sweep" + grid + c.string()).code, 0);
  EXPECT_EQ(Read(a / "sweep.csv"), Read(b / "sweep.csv"));
  std::istringstream affine(Read(a / "sweep.csv")), adams(Read(c / "sweep.csv"));
  int rows = 0;
  for (std::string l1, l2; std::getline(affine, l1) && std::getline(adams, l2); ++rows) {
    auto prefix = [](const std::string& line) {  // q1_0, v1_0, controller, status, converged
      std::size_t at = 0;
      for (int field = 0; field < 5; ++field) at = line.find(',', at) + 1;
      return line.substr(0, at);
    };
    EXPECT_EQ(prefix(l1), prefix(l2));
  }
  EXPECT_EQ(rows, 1 + 3 * 4 * 3);
  const CliRun refused = Hytrack("sweep --method affine --scenario " + kExamples + "impact-oscillator.yaml --out " + a.string() + "_x");
  EXPECT_EQ(refused.code, 2) << refused.output;
  EXPECT_NE(refused.output.find("--method = affine. Violated constraint: the model is affine"), std::string::npos)
      << refused.output;
  for (const fs::path& p : {a, b, c}) fs::remove_all(p);
}

TEST(SweepCommand, WritesOneRowPerPointAndControllerWithSetColumns) {
  const fs::path out = Temp("sweep");
  const CliRun r = Hytrack("sweep --x1 1:2:2 --x2 4:6:3 --set gains.kd=0.4:0.5:2 --controllers pd,dissipative "
                        "--set t_end=6 -j 2 --no-plots --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  std::istringstream csv(Read(out / "sweep.csv"));
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("q1_0,v1_0,gains.kd,t_end,controller,status,converged,verdict,d_eps_initial,d_eps_final", 0), 0u)
      << header;
  int rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, 2 * 3 * 2 * 2);
  EXPECT_FALSE(fs::exists(out / "roa_pd.dat"));  // more axes than x1(0), x2(0): no heat map
  fs::remove_all(out);
}

TEST(SweepCommand, HeatMapDataOverTheInitialStates) {
  const fs::path out = Temp("roa");
  const CliRun r = Hytrack("sweep --x1 0.5:2:4 --x2 2:10:5 --controllers dissipative --set t_end=9 --no-plots --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string dat = Read(out / "roa_dissipative.dat");
  EXPECT_EQ(std::count(dat.begin(), dat.end(), '\n'), 1 + 20 + 3);  // comment, points, block breaks
  EXPECT_TRUE(fs::exists(out / "roa_dissipative.gp"));
  fs::remove_all(out);
}

// Theorem 2 is checked at every swept key combination, not only at the scenario's own gains.
TEST(SweepCommand, TheoremTwoGateCoversEverySweptCombination) {
  // The paper's P satisfies (13) at k_p = 0.2 but not at k_p = 2 (with k_d = 0.4).
  const CliRun refused = Hytrack("sweep --set gains.kp=0.2:2:2 --controllers dissipative --set t_end=3 --no-plots --out " + Temp("gate").string());
  EXPECT_EQ(refused.code, 2) << refused.output;
  EXPECT_NE(refused.output.find("(at the sweep point gains.kp = 2, t_end = 3)"), std::string::npos) << refused.output;
  EXPECT_FALSE(fs::exists(Temp("gate")));
  const CliRun allowed = Hytrack("sweep --set gains.kp=0.2:2:2 --controllers dissipative,pd --set t_end=3 --no-plots --allow-unverified --out " + Temp("gate").string());
  ASSERT_EQ(allowed.code, 0) << allowed.output;
  EXPECT_NE(allowed.output.find("1 of 2 checked key combinations"), std::string::npos) << allowed.output;
  std::istringstream csv(Read(Temp("gate") / "sweep.csv"));
  std::string header, line;
  std::getline(csv, header);
  // theorem_two is the fourth column from the end (u_requested_max, saturated_fraction and the
  // message follow it).
  auto column = [](const std::string& row, int from_end) {
    std::vector<std::string> cells;
    std::stringstream ss(row);
    for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
    return cells[cells.size() - from_end];
  };
  ASSERT_EQ(column(header, 4), "theorem_two");
  std::vector<std::string> last;
  while (std::getline(csv, line)) last.push_back(column(line + " ", 4));  // the message may be empty
  EXPECT_EQ(last, (std::vector<std::string>{"1", "n/a", "0", "n/a"}));
  fs::remove_all(Temp("gate"));
}

TEST(SweepCommand, BadRangesAndKeysExitTwo) {
  EXPECT_EQ(Hytrack("sweep --x1 1:2 --out " + Temp("x").string()).code, 2);
  EXPECT_EQ(Hytrack("sweep --set gains.kp=1:0:0 --out " + Temp("x").string()).code, 2);
  const CliRun key = Hytrack("sweep --set gains.kpp=1:2:2 --out " + Temp("x").string());
  EXPECT_EQ(key.code, 2);
  EXPECT_NE(key.output.find("gains.kpp"), std::string::npos) << key.output;
  EXPECT_EQ(Hytrack("sweep -j 0 --out " + Temp("x").string()).code, 2);
  EXPECT_FALSE(fs::exists(Temp("x")));
}

TEST(StagedOutput, NeverHalfOverwritesAndNeverTouchesForeignDirectories) {
  const fs::path out = Temp("staged");
  fs::remove_all(out);
  ASSERT_EQ(Hytrack("compare --controllers dissipative --t-end 4 --no-plots --out " + out.string()).code, 0);
  const std::string first = Read(out / "summary.json");
  std::ofstream(out / "stale.txt") << "from an older run";
  // A second run replaces the directory as a whole.
  ASSERT_EQ(Hytrack("compare --controllers dissipative,pd --t-end 5 --no-plots --out " + out.string()).code, 0);
  EXPECT_NE(Read(out / "summary.json"), first);
  EXPECT_TRUE(fs::exists(out / "pd.csv"));
  EXPECT_FALSE(fs::exists(out / "stale.txt"));
  // Bad input leaves the previous output as it was.
  const std::string second = Read(out / "summary.json");
  EXPECT_EQ(Hytrack("compare --rtol -1 --out " + out.string()).code, 2);
  EXPECT_EQ(Read(out / "summary.json"), second);
  // A directory hytrack did not write is refused, untouched.
  const fs::path foreign = Temp("foreign");
  fs::create_directories(foreign);
  std::ofstream(foreign / "thesis.tex") << "precious";
  const CliRun refused = Hytrack("compare --t-end 2 --no-plots --out " + foreign.string());
  EXPECT_EQ(refused.code, 4);
  EXPECT_NE(refused.output.find("refusing to replace"), std::string::npos) << refused.output;
  EXPECT_EQ(Read(foreign / "thesis.tex"), "precious");
  EXPECT_EQ(std::distance(fs::directory_iterator(foreign), fs::directory_iterator()), 1);
  // Output of a version before the marker (a summary.json of hytrack's schema) is recognised.
  const fs::path legacy = Temp("legacy");
  fs::create_directories(legacy);
  std::ofstream(legacy / "summary.json") << "{\"controllers\": [], \"schema_version\": 1}\n";
  EXPECT_EQ(Hytrack("compare --controllers pd --t-end 2 --no-plots --out " + legacy.string()).code, 0);
  EXPECT_TRUE(fs::exists(legacy / ".hytrack-output"));
  fs::remove_all(legacy);
  // An unusable --out fails before any run, with exit 4.
  const CliRun early = Hytrack("compare --t-end 2 --no-plots --out " + (foreign / "thesis.tex").string());
  EXPECT_EQ(early.code, 4) << early.output;
  EXPECT_EQ(early.output.find("controller "), std::string::npos) << early.output;  // no table printed
  // What a killed run left behind (pid 99999999 exceeds any pid_max) is removed by the next run;
  // a leftover of a live process (this one) is not.
  const fs::path dead = out.parent_path() / ("." + out.filename().string() + ".staging-99999999");
  const fs::path live = out.parent_path() / ("." + out.filename().string() + ".staging-" + std::to_string(::getpid()));
  fs::create_directories(dead);
  fs::create_directories(live);
  std::ofstream(dead / "big.csv") << "rows of a run killed overnight";
  EXPECT_EQ(Hytrack("compare --controllers pd --t-end 2 --no-plots --out " + out.string()).code, 0);
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_TRUE(fs::exists(live));
  fs::remove_all(live);
  // No staging leftovers next to the targets.
  for (const auto& e : fs::directory_iterator(fs::temp_directory_path())) {
    EXPECT_EQ(e.path().filename().string().find(".hytrack_cli_test_" + std::to_string(::getpid())), std::string::npos)
        << e.path();
  }
  fs::remove_all(out);
  fs::remove_all(foreign);
}

}  // namespace
}  // namespace hytrack
