// n-DOF scenarios through `hytrack simulate`: the arm and the two-mass oscillator run
// and converge, the arm written as URDF runs as the built-in planar_arm, the three-link URDF
// arm runs, and bad n-DOF input is named before anything is written.

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_helpers.h"

namespace hytrack {
namespace {

namespace fs = std::filesystem;
const std::string kExamples = std::string(HYTRACK_SOURCE_DIR) + "/examples/scenarios/";

using cli_test::CliRun;
using cli_test::Hytrack;
using cli_test::Temp;

std::vector<std::vector<double>> Rows(const fs::path& csv, std::string* header) {
  std::ifstream in(csv);
  std::getline(in, *header);
  std::vector<std::vector<double>> rows;
  for (std::string line; std::getline(in, line);) {
    std::vector<double> row;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) row.push_back(std::strtod(c.c_str(), nullptr));
    rows.push_back(row);
  }
  return rows;
}

nlohmann::json Summary(const fs::path& dir) {
  std::ifstream in(dir / "summary.json");
  return nlohmann::json::parse(in);
}

TEST(NDofCommand, ArmAndTwoMassOscillatorTrackTheirGeneratedReferences) {
  for (const char* name : {"arm-floor", "two-mass"}) {
    SCOPED_TRACE(name);
    const fs::path out = Temp(name);
    const CliRun r = Hytrack("simulate " + kExamples + name + ".yaml --no-plots --out " + out.string());
    ASSERT_EQ(r.code, 0) << r.output;
    const nlohmann::json s = Summary(out);
    const nlohmann::json& c = s["controllers"][0];
    EXPECT_EQ(c["status"], "reached_end");
    EXPECT_GE(c["reference_impacts"].size(), 7u);
    EXPECT_EQ(c["reference_impacts"].size(), c["plant_impacts"].size());
    EXPECT_EQ(c["missed_impacts"].get<int>(), 0);
    EXPECT_EQ(c["extra_impacts"].get<int>(), 0);
    EXPECT_LT(std::fabs(c["last_impact_mismatch"].get<double>()), 1e-8);
    EXPECT_LT(c["e_euclid_final"].get<double>(), 1e-8);
    EXPECT_LT(c["d_eps_final"].get<double>(), 1e-8);
    EXPECT_GT(c["d_eps_initial"].get<double>(), 1e-3);
    EXPECT_TRUE(c["converged"].get<bool>());
    for (const char* file : {"pd.csv", "pd.events.csv", "joints.gp", "gap.gp", "errors.gp"}) {
      EXPECT_TRUE(fs::exists(out / file)) << file;
    }
    fs::remove_all(out);
  }
}

// The two-mass oscillator is linear and its law computed-torque PD: the exact flow applies and
// its impacts agree with Adams' and BDF's to 1e-8, for both reference sources; the arm is refused.
TEST(NDofCommand, TwoMassRunsUnderTheExactFlowAsUnderAdamsAndBdf) {
  for (const char* source : {"analytic", "integrated"}) {
    SCOPED_TRACE(source);
    std::vector<nlohmann::json> runs;
    for (const char* method : {"adams", "bdf", "affine"}) {
      const fs::path out = Temp(std::string("two-mass-") + method);
      const CliRun r = Hytrack("simulate " + kExamples + "two-mass.yaml --no-plots --method " + method +
                               " --set reference.source=" + source + " --out " + out.string());
      ASSERT_EQ(r.code, 0) << r.output;
      runs.push_back(Summary(out)["controllers"][0]);
      fs::remove_all(out);
    }
    for (std::size_t m = 1; m < runs.size(); ++m) {
      ASSERT_EQ(runs[0]["plant_impacts"].size(), runs[m]["plant_impacts"].size());
      for (std::size_t k = 0; k < runs[0]["plant_impacts"].size(); ++k) {
        EXPECT_NEAR(runs[0]["plant_impacts"][k].get<double>(), runs[m]["plant_impacts"][k].get<double>(), 1e-8) << m << " " << k;
      }
    }
  }
  const fs::path never = Temp("never-affine");
  const CliRun arm = Hytrack("simulate " + kExamples + "arm-floor.yaml --no-plots --method affine --out " + never.string());
  EXPECT_EQ(arm.code, 2);
  EXPECT_NE(arm.output.find("--method = affine. Violated constraint: the model is affine and time-invariant between events; "
                            "here the model 'planar_arm("),
            std::string::npos)
      << arm.output;
  EXPECT_FALSE(fs::exists(never));
}

// Two independent implementations: the URDF through urdfdom and KDL, the built-in planar_arm's
// closed forms. Their models agree to 1e-12 (UrdfArm.TwoLinkUrdfEqualsTheBuiltInPlanarArm);
// integrated over 4.8 s with its 9 impacts, the runs agree row by row.
TEST(NDofCommand, UrdfArmRunsAsTheBuiltInArm) {
  const fs::path a = Temp("builtin"), b = Temp("urdf");
  ASSERT_EQ(Hytrack("simulate " + kExamples + "arm-floor.yaml --no-plots --out " + a.string()).code, 0);
  const CliRun r = Hytrack("simulate " + kExamples + "urdf-two-link.yaml --no-plots --out " + b.string());
  ASSERT_EQ(r.code, 0) << r.output;
  std::string ha, hb;
  const auto ra = Rows(a / "pd.csv", &ha), rb = Rows(b / "pd.csv", &hb);
  EXPECT_EQ(ha, hb);
  ASSERT_EQ(ra.size(), rb.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < ra.size(); ++i) {
    for (std::size_t k = 0; k < 11; ++k) worst = std::max(worst, std::fabs(ra[i][k] - rb[i][k]));  // t, j, r, q, v
  }
  EXPECT_LT(worst, 1e-9);
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST(NDofCommand, ThreeLinkUrdfArmRuns) {
  const fs::path out = Temp("three");
  const CliRun r = Hytrack("simulate " + kExamples + "urdf-three-link.yaml --no-plots --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  std::string header;
  Rows(out / "pd.csv", &header);
  EXPECT_EQ(header.rfind("t,j_r,j_x,r_q1,r_q2,r_q3,r_v1,r_v2,r_v3,q1,q2,q3,v1,v2,v3,u1,u2,u3,lambda,g_N", 0), 0u) << header;
  EXPECT_EQ(Summary(out)["scenario"]["model"]["n"].get<int>(), 3);
  fs::remove_all(out);
}

TEST(NDofCommand, BadNDofInputIsNamedAndNothingIsWritten) {
  const fs::path never = Temp("never");
  struct Case {
    std::string yaml, says;
  };
  const std::string arm = "model: {type: planar_arm}\nreference: {q_impact: [0.6, -1.2], v_pre: [-2, 0], period: 0.5}\n";
  const std::vector<Case> cases = {
      {arm + "x0: {q: [-0.3, 0]}\n", "Violated constraint: outside the constraint: g_N(q0) >= 0"},
      {arm + "x0: {q: [0.6]}\n", "x0.q = [0.6]. Violated constraint: a list of 2 numbers for the model's n = 2 (it has 1)"},
      {"model: {type: planar_arm}\nreference: {q_impact: [0.3, -0.6], v_pre: [-1, 0], period: 0.8}\n",
       "bad.yaml:2: reference.period = 0.8. Violated constraint: the flight between impacts stays off the constraint, "
       "g_N > 0 on (0, period) (it touches the constraint at tau = "},
      {"model: {type: planar_arm}\nreference: {q_impact: [0.6, -1.0], v_pre: [-2, 0], period: 0.5}\n",
       "bad.yaml:2: reference.q_impact = [0.6, -1]. Violated constraint: on the constraint, |g_N(q*)| <= 1e-9 (it is 0.0876"},
      {"model: {type: planar_arm}\nreference: {q_impact: [0.6, -1.2], v_pre: [2, 0], period: 0.5}\n",
       "bad.yaml:2: reference.v_pre = [2, 0]. Violated constraint: moving into the constraint at the impact, W v- < 0"},
      {arm + "gains: {kp: [100, 80, 60]}\n",
       "gains.kp = [100, 80, 60]. Violated constraint: a number, a list of n numbers (the diagonal) or an n x n matrix, "
       "for the model's n = 2 (it has 3 entries)."},
      {"model: {type: linear, M: [[1, 2], [2, 1]], w: [1, 0]}\nreference: {q_impact: [0, 0], v_pre: [-1, 0]}\n",
       "M is positive definite"},
      {"model: {type: linear, M: [[1, 0], [0, 1]], w: [0, 0]}\nreference: {q_impact: [0, 0], v_pre: [-1, 0]}\n",
       "w != 0"},
      {"model: {type: urdf, file: " + std::string(HYTRACK_SOURCE_DIR) + "/examples/urdf/two_link_arm.urdf, tip_link: hand}\n" +
           "reference: {q_impact: [0.6, -1.2], v_pre: [-2, 0]}\n",
       "tip_link = 'hand'. Violated constraint: a link of the URDF"},
      {"model: {type: planar_arm, l1: -1}\nreference: {q_impact: [0.6, -1.2], v_pre: [-2, 0]}\n", "l1 = -1"},
      {arm + "gains: {kp: [[1, 0]]}\n", "gains.kp"},
      {arm + "typo: 1\n", "typo = '1'. Violated constraint: a known key (constants,"},
      {arm + "implementation: {sample_period: 0.01, delay: 0.02}\n",
       "implementation.delay = 0.02. Violated constraint: 0 <= delay <= sample_period = 0.01"},
      {arm + "implementation: {u_max: [1, 2, 3]}\n", "implementation.u_max = [1, 2, 3]. Violated constraint: a list of 2 numbers"},
      {arm + "implementation: {u_max: -1}\n", "implementation.u_max = [-1, -1]. Violated constraint: every bound > 0"},
      {arm + "implementation: {noise_std: 0.1}\n", "implementation.noise_std = [0.1, 0.1, 0.1, 0.1]. Violated constraint: noise only with sample_period > 0"},
      {arm + "implementation: {sample_period: 0.01, seed: -1}\n", "implementation.seed = -1. Violated constraint: a non-negative integer"},
      {arm + "implementation: {sample: 0.01}\n", "implementation.sample = '0.01'. Violated constraint: a known key (delay, noise_std, sample_period, seed, u_max)"},
  };
  // Every switching rule applies to every model (one simulator).
  const CliRun switching = Hytrack("simulate " + kExamples + "arm-floor.yaml --switching stop --no-plots --out " + never.string());
  EXPECT_EQ(switching.code, 0) << switching.output;
  fs::remove_all(never);
  for (const Case& c : cases) {
    const fs::path file = Temp("bad.yaml");
    std::ofstream(file) << c.yaml;
    const CliRun r = Hytrack("simulate " + file.string() + " --no-plots --out " + never.string());
    EXPECT_EQ(r.code, 2) << c.yaml << r.output;
    EXPECT_NE(r.output.find(c.says), std::string::npos) << c.yaml << "\n" << r.output;
    EXPECT_FALSE(fs::exists(never)) << c.yaml;
    // One full stop at the end of every refusal.
    EXPECT_EQ(r.output.find(".."), std::string::npos) << r.output;
  }
}

// urdfdom's own log lines ("Error: ... at line 461 in ./urdf_parser/src/joint.cpp") become the
// reason in hytrack's message.
TEST(NDofCommand, ABrokenUrdfIsRefusedWithUrdfdomsReasonOnly) {
  const fs::path urdf = Temp("broken.urdf"), file = Temp("broken-urdf.yaml"), never = Temp("never-urdf");
  std::ofstream(urdf) << "<robot name='x'><link name='a'/><link name='b'/><joint name='j' type='revolute'>"
                         "<parent link='a'/><child link='b'/></joint></robot>";
  std::ofstream(file) << "model: {type: urdf, file: " << urdf.string() << ", tip_link: b}\nreference: {q_impact: [0.6], v_pre: [-2]}\n";
  const CliRun r = Hytrack("simulate " + file.string() + " --no-plots --out " + never.string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find(":1: model.file = '" + urdf.string() + "'. Violated constraint: " + urdf.string() +
                          ": not a valid URDF (urdfdom: Joint [j] is of type REVOLUTE but it does not specify limits)."),
            std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("urdf_parser/src"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(never));
}

TEST(NDofCommand, SetTakesListsAndItsRefusalsSaySo) {
  const fs::path out = Temp("set-lists");
  // A list is a gain's diagonal, a list of rows its matrix, as in the file.
  for (const char* kp : {"[100,80]", "[[100,0],[0,80]]"}) {
    const CliRun r = Hytrack("simulate " + kExamples + "arm-floor.yaml --controllers pd --set gains.kp=" + kp +
                             " --t-end 1 --no-plots --out " + out.string());
    EXPECT_EQ(r.code, 0) << kp << "\n" << r.output;
    EXPECT_EQ(Summary(out)["scenario"]["controllers"][0]["kp"].dump(), "[[100.0,0.0],[0.0,80.0]]") << kp;
  }
  // A value --set wrote has no line in the file, even where the file has the key.
  const CliRun e = Hytrack("simulate " + kExamples + "arm-floor.yaml --set model.restitution=1.5 --no-plots --out " + out.string());
  EXPECT_EQ(e.code, 2) << e.output;
  EXPECT_NE(e.output.find("arm-floor.yaml: model.restitution = 1.5. Violated constraint: 0 < restitution <= 1. (set on the command line)"),
            std::string::npos)
      << e.output;
  const CliRun broken = Hytrack("simulate " + kExamples + "arm-floor.yaml --set gains.kp=[100,80 --no-plots --out " + out.string());
  EXPECT_EQ(broken.code, 2) << broken.output;
  EXPECT_NE(broken.output.find("--set gains.kp = [100,80. Violated constraint: a number, a word, or a YAML list or map"),
            std::string::npos)
      << broken.output;
  fs::remove_all(out);
}

}  // namespace

namespace {

// The q* it prints lies on the floor: a scenario built from it is accepted as a reference.
TEST(NDofCommand, CheckSolvesForAnImpactConfigurationOnTheConstraint) {
  const CliRun r = Hytrack("check " + kExamples + "arm-floor.yaml --solve-impact-configuration 0.6,-1.0");
  ASSERT_EQ(r.code, 0) << r.output;
  const std::size_t at = r.output.find("q* = [");
  ASSERT_NE(at, std::string::npos) << r.output;
  const std::string q = r.output.substr(at + 5, r.output.find(']', at) - at - 4);
  const fs::path file = Temp("solved.yaml"), out = Temp("solved");
  std::ofstream(file) << "model: {type: planar_arm}\nreference: {q_impact: " << q << ", v_pre: [-2, 0], period: 0.5}\n";
  const CliRun run = Hytrack("simulate " + file.string() + " --t-end 1 --no-plots --out " + out.string());
  EXPECT_EQ(run.code, 0) << q << "\n" << run.output;
  const CliRun wrong = Hytrack("check " + kExamples + "arm-floor.yaml --solve-impact-configuration 0.6");
  EXPECT_EQ(wrong.code, 2);
  EXPECT_NE(wrong.output.find("--solve-impact-configuration: guess = [0.6]. Violated constraint: 2 finite numbers"), std::string::npos)
      << wrong.output;
  fs::remove_all(out);
}

TEST(NDofCommand, CheckReportsAssumptionOneForTheGeneratedReference) {
  const CliRun r = Hytrack("check " + kExamples + "arm-floor.yaml");
  // As for 1 DOF, only the mirror law fails: its ε = 1 is not the arm's 0.7. Law (12) holds
  // Theorem 2's conditions at q*, and away from it they are not proven (the arm's M and W vary).
  EXPECT_EQ(r.code, 1) << r.output;
  for (const char* says : {"[holds] non-Zeno: 9 impacts, shortest interval 0.5 s", "[holds] bounded", "[holds] off the constraint",
                           "[holds] M(q) > 0 along the reference", "[holds] unchanged by a jump of either copy or both",
                           "[holds] Theorem 2's conditions on P and the gains: at q*; away from it not proven", "not proven: the impact map is linearised at q*",
                           "Not satisfied:\n  ideal: law's eps equals the plant's\n"}) {
    EXPECT_NE(r.output.find(says), std::string::npos) << says << "\n" << r.output;
  }
  const CliRun linear = Hytrack("check " + kExamples + "two-mass.yaml");
  EXPECT_NE(linear.output.find("[holds] Theorem 2's conditions on P and the gains: proven for this model"), std::string::npos) << linear.output;
}

}  // namespace
}  // namespace hytrack

namespace hytrack {
namespace {

TEST(NDofCommand, SweepOverTwoInitialJointAnglesDrawsAHeatMap) {
  const fs::path out = Temp("sweep");
  const CliRun r = Hytrack("sweep --scenario " + kExamples + "arm-floor.yaml --controllers pd --set x0.q.0=0.55:0.7:4 --set x0.q.1=-1.25:-1.15:3 -j 2 --no-plots --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  std::string header;
  const auto rows = Rows(out / "sweep.csv", &header);
  EXPECT_EQ(header.rfind("q1_0,q2_0,controller,status,converged,verdict,d_eps_initial,d_eps_final", 0), 0u) << header;
  ASSERT_EQ(rows.size(), 12u);
  EXPECT_TRUE(fs::exists(out / "roa_pd.dat"));
  EXPECT_TRUE(fs::exists(out / "roa_pd.gp"));
  // The rows do not depend on the thread count.
  const fs::path one = Temp("sweep1");
  ASSERT_EQ(Hytrack("sweep --scenario " + kExamples + "arm-floor.yaml --controllers pd --set x0.q.0=0.55:0.7:4 --set x0.q.1=-1.25:-1.15:3 -j 1 --no-plots --out " + one.string()).code, 0);
  EXPECT_EQ(cli_test::Read(out / "sweep.csv"), cli_test::Read(one / "sweep.csv"));
  fs::remove_all(out);
  fs::remove_all(one);
}

TEST(NDofCommand, SweepPointsInsideTheConstraintAreRefusedInTheScenariosKeys) {
  const fs::path out = Temp("sweep-inside");
  const CliRun r = Hytrack("sweep --scenario " + kExamples + "arm-floor.yaml --controllers pd --set x0.q.0=-0.5:0.7:2 "
                           "--set x0.q.1=-1.2:-1.2:1 --no-plots --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string says = "x0.q = [-0.5, -1.2]. Violated constraint: outside the constraint: g_N(q0) >= 0";
  EXPECT_NE(r.output.find("hytrack sweep: 1 of 2 runs were refused (status invalid_input, message in sweep.csv); the first at "
                          "q1_0 = -0.5, q2_0 = -1.2 (pd): " + says),
            std::string::npos)
      << r.output;
  const std::string csv = cli_test::Read(out / "sweep.csv");
  EXPECT_NE(csv.find("-0.5,-1.2,pd,invalid_input,"), std::string::npos) << csv;
  EXPECT_NE(csv.find(says), std::string::npos) << csv;
  EXPECT_EQ(csv.find("HybridProblem"), std::string::npos) << csv;
  fs::remove_all(out);
}

}  // namespace
}  // namespace hytrack

namespace hytrack {
namespace {

TEST(NDofCommand, MatlabExportHoldsTheNColumns) {
  const fs::path out = Temp("mat");
  const CliRun r = Hytrack("simulate " + kExamples + "urdf-three-link.yaml --t-end 1.2 --format csv,mat --no-plots --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  ASSERT_TRUE(fs::exists(out / "results.mat"));
  // The MAT file is read back field by field in NewUser.MatlabExportHoldsWhatTheCsvsHold; here its
  // columns are the n-DOF CSV's, so the same reader serves both.
  std::string header;
  Rows(out / "pd.csv", &header);
  EXPECT_NE(header.find("q3,v1"), std::string::npos) << header;
  EXPECT_GT(fs::file_size(out / "results.mat"), 1000u);
  fs::remove_all(out);
}

// A law's option as a sweep axis, addressed by the law's name, and a fixed word (--set
// solver.method=bdf) that the sweep's definition records.
TEST(NDofCommand, SweepReachesALawsOptionByNameAndKeepsFixedWords) {
  std::string text = cli_test::Read(kExamples + "two-mass.yaml");
  const std::string listed = "controllers: [pd, dissipative, ideal]";
  ASSERT_NE(text.find(listed), std::string::npos);
  const fs::path file = Temp("rs.yaml"), written = Temp("rs_written.yaml");
  std::ofstream(file) << std::string(text).replace(text.find(listed), listed.size(), "controllers: [pd, hybrid-pd]");
  std::ofstream(written) << std::string(text).replace(text.find(listed), listed.size(),
                                                      "controllers: [pd, {name: hybrid-pd, detection_delay: 0.002}]");
  const fs::path out = Temp("rs_sweep"), one = Temp("rs_one");
  CliRun r = Hytrack("sweep --scenario " + file.string() + " --set x0.q.0=0.05:0.1:2 --set controllers.hybrid-pd.detection_delay=0:0.002:2" +
                     " --set solver.method=bdf --no-plots --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  std::string header;
  const auto rows = Rows(out / "sweep.csv", &header);
  EXPECT_EQ(header.rfind("q1_0,controllers.hybrid-pd.detection_delay,controller,", 0), 0u) << header;
  ASSERT_EQ(rows.size(), 8u);  // 2 x 2 points, 2 laws
  r = Hytrack("sweep --scenario " + written.string() + " --set x0.q.0=0.05:0.1:2 --set solver.method=bdf --no-plots --out " + one.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const auto direct = Rows(one / "sweep.csv", &header);
  ASSERT_EQ(direct.size(), 4u);
  // Rows (x0.q.0, 0.002, law) of the first sweep are the second's (x0.q.0, law), column for column.
  for (int point = 0; point < 2; ++point) {
    for (int law = 0; law < 2; ++law) {
      const std::vector<double>& a = rows[static_cast<std::size_t>(point * 4 + 2 + law)];
      const std::vector<double>& b = direct[static_cast<std::size_t>(point * 2 + law)];
      ASSERT_EQ(a.size(), b.size() + 1);
      EXPECT_EQ(a[1], 0.002);
      for (std::size_t c = 2; c < a.size(); ++c) {
        if (!(std::isnan(a[c]) && std::isnan(b[c - 1]))) {
          EXPECT_EQ(a[c], b[c - 1]) << "point " << point << " law " << law << " column " << c;
        }
      }
    }
  }
  // A law the scenario does not list: refused before any point runs, naming the key.
  r = Hytrack("sweep --scenario " + file.string() + " --set controllers.ideal.window=0:0.1:2 --no-plots --out " + Temp("rs_bad").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("--set controllers.ideal.window = 0. Violated constraint: 'ideal' is an index of the list (0 to 2 - 1) "
                          "or the name of a law in it (pd, hybrid-pd)"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(Temp("rs_bad")));
  // A key the scenario format does not have (q0 for x0.q): refused likewise, where every point
  // used to come out invalid_input with exit status 0.
  r = Hytrack("sweep --scenario " + file.string() + " --set q0.0=0:0.1:2 --no-plots --out " + Temp("rs_bad").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("q0 = {0: 0}. Violated constraint: a known key ("), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(Temp("rs_bad")));
  // Parts with different fixed words are different sweeps: the merge names the difference.
  const fs::path p1 = Temp("rs_p1"), p2 = Temp("rs_p2"), merged = Temp("rs_merged");
  ASSERT_EQ(Hytrack("sweep --scenario " + file.string() + " --set x0.q.0=0.05:0.1:2 --set solver.method=bdf --part 1/2 --no-plots --out " + p1.string()).code, 0);
  ASSERT_EQ(Hytrack("sweep --scenario " + file.string() + " --set x0.q.0=0.05:0.1:2 --part 2/2 --no-plots --out " + p2.string()).code, 0);
  r = Hytrack("sweep-merge " + p1.string() + " " + p2.string() + " --out " + merged.string());
  EXPECT_NE(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("solver.method=bdf"), std::string::npos) << r.output;
  for (const fs::path& p : {file, written, out, one, p1, p2, merged}) fs::remove_all(p);
}

}  // namespace
}  // namespace hytrack
