// What a new user tripped over, each defect checked through the command line: --dt 0,
// --set with a word, messages that name what the user wrote, simulate's options, one reference
// impact list per comparison, and the MATLAB export read back with matio.

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <matio.h>
#include <nlohmann/json.hpp>

#include "cli_helpers.h"

namespace hytrack {
namespace {

namespace fs = std::filesystem;

using cli_test::CliRun;
using cli_test::Hytrack;
using cli_test::Read;
using cli_test::Temp;

std::vector<std::vector<std::string>> Csv(const fs::path& p) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(p);
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    rows.push_back(cells);
  }
  return rows;
}

// Defect 4: the README and the grid refusal recommend --dt 0; it records only the start, the
// jump rows (two per event) and the end.
TEST(NewUser, DtZeroRecordsOnlyTheJumpRows) {
  const fs::path out = Temp("dt0");
  const CliRun r = Hytrack("compare --dt 0 --controllers dissipative --no-plots --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const auto rows = Csv(out / "dissipative.csv");
  const auto events = Csv(out / "dissipative.events.csv");
  ASSERT_GE(rows.size(), 3u);
  EXPECT_EQ(rows[1][0], "0");
  EXPECT_EQ(rows.back()[0], "30");
  // header + start + end + a pre and a post row per event that changes the state or the mode
  EXPECT_LE(rows.size(), 3 + 2 * (events.size() - 1));
  EXPECT_LT(rows.size(), 200u);  // not the 3001-row grid
  fs::remove_all(out);
}

// Defect 5: a word where a scenario file takes one (gains.P: synthesize).
TEST(NewUser, SetTakesWordsAsTheScenarioFileDoes) {
  const fs::path out = Temp("synth");
  CliRun r = Hytrack("compare --set gains.P=synthesize --set gains.kp=0.1 --controllers dissipative --no-plots --out " +
                     out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json s = nlohmann::json::parse(Read(out / "summary.json"));
  // P synthesized for k_p = 0.1, k_d = 0.4 (the paper's P violates (13) there, which the gate
  // refuses): the solution of AᵀP + PA = −Q with A = [[0, 1], [−k_p, −k_d]] and Q = I/2.
  const nlohmann::json& P = s["scenario"]["controllers"][0]["P"];
  const double p11 = P[0][0], p12 = P[0][1], p21 = P[1][0], p22 = P[1][1];
  const double kp = 0.1, kd = 0.4;
  EXPECT_DOUBLE_EQ(p12, p21);
  EXPECT_NEAR(-2.0 * kp * p12, -0.5, 1e-12);                // (1, 1) of AᵀP + PA
  EXPECT_NEAR(p11 - kd * p12 - kp * p22, 0.0, 1e-12);       // (1, 2)
  EXPECT_NEAR(2.0 * p12 - 2.0 * kd * p22, -0.5, 1e-12);     // (2, 2)
  fs::remove_all(out);
  r = Hytrack("compare --set solver.method=bdf --controllers pd --t-end 3 --no-plots --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(nlohmann::json::parse(Read(out / "summary.json"))["scenario"]["solver"]["method"], "bdf");
  fs::remove_all(out);
  // A gain sweep whose P violates (13) is refused with the advice, and the advice works.
  r = Hytrack("sweep --set gains.kp=0.1:1:3 --controllers dissipative --out " + out.string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("--set gains.P=synthesize"), std::string::npos) << r.output;
  r = Hytrack("sweep --set gains.kp=0.1:1:3 --set gains.P=synthesize --controllers dissipative --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(Csv(out / "sweep.csv").size(), 4u);
  fs::remove_all(out);
  r = Hytrack("compare --set gains.kp=fast --no-plots --out " + out.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("gains.kp = 'fast'. Violated constraint: a number"), std::string::npos) << r.output;
}

// Defect 7: messages name the option or the key the user wrote, once.
TEST(NewUser, MessagesNameWhatTheUserWrote) {
  const fs::path never = Temp("never");
  struct Case {
    std::string args, says;
  };
  const fs::path undefined = Temp("undefined.yaml");
  std::ofstream(undefined) << "plant:\n  force: \"-G*x1\"\n";
  const fs::path short_x0 = Temp("short.yaml");
  std::ofstream(short_x0) << "x0: [1]\n";
  const fs::path bad_law = Temp("law.yaml");
  std::ofstream(bad_law) << "controllers: [{name: mine, type: expression, switching: [x1], modes: [{signs: [1], control: 0}]}]\n";
  const std::vector<Case> cases = {
      {"compare --controllers lqr", "--controllers = 'lqr'. Violated constraint"},
      {"compare --method rk4", "--method = 'rk4'. Violated constraint"},
      {"compare --t-end -1", "--t-end = -1. Violated constraint"},
      {"compare --rtol 0", "--rtol = 0. Violated constraint"},
      {"compare --scenario " + undefined.string(), "'G' is not defined (at character 2): declare it under constants:"},
      {"compare --scenario " + short_x0.string(), "x0 = [1]. Violated constraint: a list of 2 numbers [position, velocity] (it has 1)"},
      {"compare --scenario " + bad_law.string(), "controllers[0].modes[0].signs = '1'. Violated constraint: only +, - and * in law 'mine'."},
  };
  for (const Case& c : cases) {
    const CliRun r = Hytrack(c.args + " --no-plots --out " + never.string());
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.says), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_EQ(r.output.find("Scenario::"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("SimulatorOptions::"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("HybridProblem::"), std::string::npos) << r.output;
    const std::size_t first = r.output.find("Violated constraint");
    EXPECT_EQ(r.output.find("Violated constraint", first + 1), std::string::npos) << "nested: " << r.output;
    EXPECT_EQ(r.output.find("position 1"), std::string::npos) << "two positions: " << r.output;
  }
  EXPECT_FALSE(fs::exists(never));
  // --help does not claim the paper's horizon for a scenario that has its own.
  const CliRun help = Hytrack("compare --help");
  EXPECT_EQ(help.output.find("--t-end FLOAT=30"), std::string::npos) << help.output;
  EXPECT_NE(help.output.find("default: the scenario's t_end"), std::string::npos) << help.output;
}

// Defect 8: simulate takes compare's options.
TEST(NewUser, SimulateTakesControllersHorizonAndMethod) {
  const fs::path out = Temp("simulate");
  const CliRun r = Hytrack("simulate " + std::string(HYTRACK_SOURCE_DIR) +
                           "/examples/scenarios/paper.yaml --controllers pd --t-end 5 --method bdf --no-plots --out " +
                           out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json s = nlohmann::json::parse(Read(out / "summary.json"));
  ASSERT_EQ(s["controllers"].size(), 1u);
  EXPECT_EQ(s["controllers"][0]["name"], "pd");
  EXPECT_EQ(s["controllers"][0]["end_time"].get<double>(), 5.0);
  EXPECT_EQ(s["scenario"]["solver"]["method"], "bdf");
  fs::remove_all(out);
}

// compare, sweep, simulate and check all take the scenario file as their positional FILE
// (compare and sweep also as --scenario, not both).
TEST(NewUser, EveryCommandTakesTheScenarioFileAsItsArgument) {
  const std::string file = std::string(HYTRACK_SOURCE_DIR) + "/examples/scenarios/bouncing-mass.yaml";
  const fs::path a = Temp("compare_file"), b = Temp("compare_flag"), c = Temp("sweep_file");
  const CliRun positional = Hytrack("compare " + file + " --t-end 2 --no-plots --out " + a.string());
  ASSERT_EQ(positional.code, 0) << positional.output;
  const CliRun flag = Hytrack("compare --scenario " + file + " --t-end 2 --no-plots --out " + b.string());
  ASSERT_EQ(flag.code, 0) << flag.output;
  const nlohmann::json sa = nlohmann::json::parse(Read(a / "summary.json"));
  const nlohmann::json sb = nlohmann::json::parse(Read(b / "summary.json"));
  EXPECT_EQ(sa["scenario"], sb["scenario"]);
  const CliRun sweep = Hytrack("sweep " + file + " --set t_end=2:2:1 -j1 --no-plots --out " + c.string());
  ASSERT_EQ(sweep.code, 0) << sweep.output;
  EXPECT_TRUE(fs::exists(c / "sweep.csv"));
  const CliRun both = Hytrack("compare " + file + " --scenario " + file + " --no-plots --out " + a.string());
  EXPECT_NE(both.code, 0);
  EXPECT_NE(both.output.find("excludes"), std::string::npos) << both.output;
  for (const fs::path& p : {a, b, c}) fs::remove_all(p);
}

// Defect 6: the reference of the paper's example impacts at t = 3k, so at t_end = 30 exactly;
// whether the integrator puts that impact at 29.99999997 or past 30 depends on the law's steps.
// Impacts within the horizon tolerance are counted for neither copy: every law lists the same
// 9 reference impacts at 3, 6, …, 27, and no converged law reports an extra plant impact.
TEST(NewUser, OneReferenceGivesOneImpactListInAComparison) {
  const fs::path out = Temp("horizon");
  const CliRun r = Hytrack("compare --no-plots --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json s = nlohmann::json::parse(Read(out / "summary.json"));
  for (const nlohmann::json& c : s["controllers"]) {
    ASSERT_EQ(c["reference_impacts"].size(), 9u) << c["name"];
    for (int k = 0; k < 9; ++k) EXPECT_NEAR(c["reference_impacts"][k].get<double>(), 3.0 * (k + 1), 1e-7) << c["name"];
    if (c["converged"].get<bool>()) {
      EXPECT_EQ(c["extra_impacts"].get<int>(), 0) << c["name"];
    }
  }
  fs::remove_all(out);
}

// Defect 9: a finite horizon tells "slower" from "not attracted". With ε = 0.8, G = 9.81, v = 4
// and the analytic reference, the ideal law from x(0) = (5, 9) has not met the criterion at
// t_end = 20 but decays: `converging`, with time_to_converge = t_end + ln(d_ε(t_end)/target)/rate.
// Run to that time (plus a margin) and it has converged; PD on the paper's example is `stuck`.
TEST(NewUser, VerdictsSeparateSlowerFromNotAttracted) {
  const std::string base = "compare --reference analytic --controllers ideal --set bouncing_ball.gravity=9.81 "
                           "--set plant.restitution=0.8 --set bouncing_ball.launch_speed=4 --set x1_0=5 --set x2_0=9 --no-plots ";
  const fs::path out = Temp("verdict");
  CliRun r = Hytrack(base + "--t-end 20 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  nlohmann::json c = nlohmann::json::parse(Read(out / "summary.json"))["controllers"][0];
  ASSERT_EQ(c["verdict"], "converging") << c.dump();
  EXPECT_FALSE(c["converged"].get<bool>());
  const double rate = c["observed_rate"], d_end = c["d_eps_final"], d0 = c["d_eps_initial"];
  const double predicted = c["time_to_converge"];
  EXPECT_NEAR(predicted, 20.0 + std::log(d_end / (1e-3 * std::max(1.0, d0))) / rate, 1e-9);
  ASSERT_GT(predicted, 20.0);
  ASSERT_LT(predicted, 60.0);
  r = Hytrack(base + "--t-end " + std::to_string(std::ceil(predicted) + 10.0) + " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  c = nlohmann::json::parse(Read(out / "summary.json"))["controllers"][0];
  EXPECT_EQ(c["verdict"], "converged") << c.dump();
  EXPECT_TRUE(c["time_to_converge"].is_null());
  r = Hytrack("compare --controllers pd --no-plots --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(nlohmann::json::parse(Read(out / "summary.json"))["controllers"][0]["verdict"], "stuck");
  fs::remove_all(out);
}

// Defect 9, second half: an integrated reference that breaks Assumption 1 within the horizon is
// said once, with the count of the runs it ended, not left to be found in N rows.
TEST(NewUser, SweepSaysWhenTheReferenceEndsItsRuns) {
  const fs::path out = Temp("ref_sweep");
  const CliRun r = Hytrack("sweep --x1 0:5:3 --x2 -5:15:3 --set bouncing_ball.gravity=9.81 --set plant.restitution=0.8 "
                           "--set bouncing_ball.launch_speed=4 --set t_end=60 --controllers dissipative --no-plots --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string csv = Read(out / "sweep.csv");
  long failures = 0;
  for (std::size_t at = 0; (at = csv.find(",reference_violates_assumption_1,", at)) != std::string::npos; ++at) ++failures;
  ASSERT_GT(failures, 0) << csv;
  EXPECT_NE(r.output.find(std::to_string(failures) + " of 9 runs ended with reference_violates_assumption_1"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("--set reference.source=analytic"), std::string::npos) << r.output;
  fs::remove_all(out);
}

// --format mat: every arc, every event log and the summary in results.mat, equal to the CSVs.
TEST(NewUser, MatlabExportHoldsWhatTheCsvsHold) {
  const fs::path out = Temp("mat");
  const CliRun r = Hytrack("compare --format csv,mat --t-end 10 --no-plots --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  mat_t* mat = Mat_Open((out / "results.mat").c_str(), MAT_ACC_RDONLY);
  ASSERT_NE(mat, nullptr);
  for (const char* law : {"pd", "ideal", "dissipative"}) {
    SCOPED_TRACE(law);
    const auto rows = Csv(out / (std::string(law) + ".csv"));
    matvar_t* arc = Mat_VarRead(mat, law);
    ASSERT_NE(arc, nullptr);
    for (const char* column : {"t", "q1", "v1", "r_q1", "u1", "lambda", "contact", "d_eps", "mode"}) {
      matvar_t* field = Mat_VarGetStructFieldByName(arc, column, 0);
      ASSERT_NE(field, nullptr) << column;
      ASSERT_EQ(field->class_type, MAT_C_DOUBLE);
      ASSERT_EQ(field->dims[0], rows.size() - 1);
      std::size_t col = 0;
      while (rows[0][col] != column) ++col;
      const double* v = static_cast<const double*>(field->data);
      for (std::size_t i = 1; i < rows.size(); i += 97) {
        EXPECT_EQ(v[i - 1], std::strtod(rows[i][col].c_str(), nullptr)) << column << " row " << i;
      }
    }
    matvar_t* events = Mat_VarGetStructFieldByName(arc, "events", 0);
    ASSERT_NE(events, nullptr);
    matvar_t* kind = Mat_VarGetStructFieldByName(events, "kind", 0);
    ASSERT_NE(kind, nullptr);
    EXPECT_EQ(kind->class_type, MAT_C_CELL);
    EXPECT_EQ(kind->dims[0], Csv(out / (std::string(law) + ".events.csv")).size() - 1);
    Mat_VarFree(arc);
  }
  matvar_t* summary = Mat_VarRead(mat, "summary_json");
  ASSERT_NE(summary, nullptr);
  const std::string text(static_cast<const char*>(summary->data), summary->dims[1]);
  EXPECT_EQ(text, Read(out / "summary.json"));
  Mat_VarFree(summary);
  Mat_Close(mat);
  fs::remove_all(out);
}

// Over 60 s the integrated reference that reference spreading extends drifts 0.13 s from the
// closed form; the narrative says so and names the remedy, and with it the law converges.
TEST(NewUser, NarrativeSaysWhenTheIntegratedReferenceDrifts) {
  const fs::path out = Temp("drift");
  CliRun r = Hytrack("compare --t-end 60 --controllers reference-spreading --no-plots --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  // The sentence reports the run's own reference_impact_drift, which passes the 1e-3 s limit.
  const double drift = nlohmann::json::parse(Read(out / "summary.json"))["controllers"][0]["reference_impact_drift"];
  EXPECT_GT(drift, 1e-3);
  EXPECT_NE(r.output.find("The integrated reference's impacts drifted up to "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(" s from the closed form's (more than 0.001 s)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--reference analytic"), std::string::npos) << r.output;
  r = Hytrack("compare --t-end 60 --controllers reference-spreading --reference analytic --no-plots --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(r.output.find("drifted"), std::string::npos) << r.output;
  EXPECT_EQ(nlohmann::json::parse(Read(out / "summary.json"))["controllers"][0]["verdict"], "converged") << r.output;
  fs::remove_all(out);
}

}  // namespace
}  // namespace hytrack
