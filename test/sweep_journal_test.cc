// The sweep journal: what makes two sweeps the same one, records that survive a kill
// in the middle of a write, and the replay in grid order that a resumed sweep writes from.

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hytrack/scenario/sweep.h"
#include "hytrack/scenario/sweep_definition.h"
#include "hytrack/scenario/sweep_journal.h"

namespace hytrack {
namespace {
namespace fs = std::filesystem;

SweepDefinition Definition() {
  SweepDefinition d;
  d.scenario_file = "s.yaml";
  d.scenario = "t_end: 12  # horizon\ngains:\n  kd: 0.5\n  P: synthesize\ncontrollers: [pd, dissipative]\n";
  d.axes = {SweepAxis::Parse("x1_0=0:1:3"), SweepAxis::Parse("x2_0=2"), SweepAxis::Parse("gains.kp=0.1:0.3:4")};
  d.controllers = {"pd", "dissipative"};
  d.version = HytrackVersion();
  return d;
}

fs::path Fresh(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("hytrack_journal_test_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(dir);
  return dir;
}

std::string Rows(long point) {
  return "pd,row of " + std::to_string(point) + "\ndissipative,row of " + std::to_string(point) + "\n";
}

std::map<long, std::string> Replayed(const SweepJournal& j) {
  std::map<long, std::string> seen;
  long last = -1;
  j.Replay([&](long p, const std::string& rows) {
    EXPECT_GT(p, last);  // grid order
    last = p;
    seen[p] = rows;
  });
  return seen;
}

TEST(SweepDefinition, SerializesAndParsesBackExactly) {
  SweepDefinition d = Definition();
  d.scenario += "weird: \"tab\there\"   \n\n";  // trailing blanks and tabs survive
  d.fixed = {"gains.P=synthesize"};
  d.method = "affine";
  d.part = 2;
  d.parts = 5;
  const SweepDefinition back = SweepDefinition::Parse(d.Serialize(), "test");
  EXPECT_EQ(back.scenario, d.scenario);
  EXPECT_EQ(back.Serialize(), d.Serialize());
  EXPECT_EQ(d.Difference(back), "");
  EXPECT_EQ(back.Points(), 12);
  EXPECT_EQ(back.PartPoints(), 3);  // points 1, 6 and 11 of 0…11 (p mod 5 = 1)
  EXPECT_THROW(SweepDefinition::Parse("format: other\n", "test"), std::invalid_argument);
}

TEST(SweepDefinition, NamesTheFirstDifference) {
  const SweepDefinition d = Definition();
  SweepDefinition now = d;
  now.scenario = "# reformatted, same values\ncontrollers: [pd, dissipative]\ngains: {P: synthesize, kd: 5e-1}\nt_end: 12.0\n";
  EXPECT_EQ(d.Difference(now), "");  // comments, layout and a number's spelling do not count
  now.scenario = "t_end: 12\ngains:\n  kd: 0.6\n  P: synthesize\ncontrollers: [pd, dissipative]\n";
  EXPECT_EQ(d.Difference(now), "scenario key gains.kd: 0.5, now 0.6");
  now.scenario = "t_end: 12\ngains:\n  kd: 0.5\n  P: synthesize\ncontrollers: [pd, ideal]\n";
  EXPECT_EQ(d.Difference(now), "scenario key controllers.1: dissipative, now ideal");
  now.scenario = d.scenario + "solver: {method: bdf}\n";
  EXPECT_EQ(d.Difference(now), "scenario key solver: (absent), now {method: bdf}");
  now = d;
  now.axes[2] = SweepAxis::Parse("gains.kp=0.1:0.3:5");
  EXPECT_EQ(d.Difference(now), "axis 3: gains.kp=0.1:0.3:4, now gains.kp=0.1:0.3:5");
  now = d;
  now.controllers = {"pd"};
  EXPECT_EQ(d.Difference(now), "controllers: pd,dissipative, now pd");
  now = d;
  now.version = "0.0.9";
  EXPECT_NE(d.Difference(now).find("hytrack_version"), std::string::npos);
  now = d;
  now.part = 1;
  now.parts = 2;
  EXPECT_EQ(d.Difference(now), "part: 1/1, now 1/2");
  EXPECT_EQ(d.Difference(now, false), "");
}

TEST(SweepJournal, ReplaysEveryRecordInGridOrderAcrossSessionsAndRanks) {
  const fs::path dir = Fresh("replay");
  const SweepDefinition d = Definition();
  {
    SweepJournal j = SweepJournal::Lead(dir, d, false);
    EXPECT_FALSE(j.resumed());
    EXPECT_EQ(j.Missing().size(), 12u);
    for (long p : {0, 2, 3, 7}) j.Append(p, Rows(p));
    EXPECT_THROW(j.Append(5, Rows(5)), std::logic_error);  // points increase within a session
  }
  {
    EXPECT_THROW(SweepJournal::Lead(dir, d, false), std::invalid_argument);  // unfinished: --resume
    SweepJournal j = SweepJournal::Lead(dir, d, true);
    EXPECT_TRUE(j.resumed());
    EXPECT_EQ(j.session(), 2);
    EXPECT_EQ(j.done_count(), 4);
    EXPECT_EQ(j.Missing(), (std::vector<long>{1, 4, 5, 6, 8, 9, 10, 11}));
    SweepJournal other = SweepJournal::Follow(dir, d, j.session(), 1);
    for (long p : {1, 5, 8, 10}) j.Append(p, Rows(p));
    for (long p : {4, 6, 9, 11}) other.Append(p, Rows(p));
    EXPECT_EQ(other.done_count(), 4);  // this session's rows are not "done before"
    const std::map<long, std::string> seen = Replayed(j);
    ASSERT_EQ(seen.size(), 12u);
    for (const auto& [p, rows] : seen) EXPECT_EQ(rows, Rows(p));
    j.Remove();
  }
  EXPECT_FALSE(fs::exists(dir));
}

// What a kill -9 in the middle of a write leaves: a record cut short, anywhere in its bytes.
// It is not a record, the point runs again, and nothing before it is lost.
TEST(SweepJournal, ARecordCutShortAnywhereIsNotARecord) {
  const SweepDefinition d = Definition();
  const std::string last = "7\tpd,row of 7\n7\tdissipative,row of 7\n";
  for (std::size_t cut = 0; cut <= last.size(); ++cut) {
    const fs::path dir = Fresh("cut");
    {
      SweepJournal j = SweepJournal::Lead(dir, d, false);
      for (long p : {0, 3}) j.Append(p, Rows(p));
    }
    std::ofstream(dir / "rows-1-0.tsv", std::ios::app | std::ios::binary) << last.substr(0, cut);
    SweepJournal j = SweepJournal::Lead(dir, d, true);
    const bool whole = cut == last.size();
    EXPECT_EQ(j.done_count(), whole ? 3 : 2) << cut;
    EXPECT_EQ(j.Done(7), whole) << cut;
    EXPECT_EQ(Replayed(j).size(), whole ? 3u : 2u) << cut;
    j.Append(7, Rows(7));  // the next session runs it again, in a file of its own
    EXPECT_EQ(Replayed(j).size(), 3u) << cut;
    j.Remove();
  }
}

TEST(SweepJournal, RefusesAnotherSweepAndASecondWriter) {
  const fs::path dir = Fresh("refuse");
  const SweepDefinition d = Definition();
  SweepJournal j = SweepJournal::Lead(dir, d, false);
  j.Append(0, Rows(0));
  try {
    SweepJournal::Lead(dir, d, true);  // the lock is held
    ADD_FAILURE() << "a second leader was allowed";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("holds its lock"), std::string::npos) << e.what();
  }
  j.Remove();
  SweepJournal first = SweepJournal::Lead(dir, d, false);
  first.Append(1, Rows(1));
  first.Remove();
  {
    SweepJournal again = SweepJournal::Lead(dir, d, false);
    again.Append(1, Rows(1));
  }
  SweepDefinition changed = d;
  changed.scenario = "t_end: 13\ngains:\n  kd: 0.5\n  P: synthesize\ncontrollers: [pd, dissipative]\n";
  try {
    SweepJournal::Lead(dir, changed, true);
    ADD_FAILURE() << "a changed scenario was resumed";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("scenario key t_end: 12, now 13"), std::string::npos) << e.what();
  }
  // A row of a point outside the part is a corrupt journal, not a row to write.
  SweepDefinition part = d;
  part.part = 2;
  part.parts = 2;
  const fs::path other = Fresh("part");
  {
    SweepJournal p = SweepJournal::Lead(other, part, false);
    EXPECT_EQ(p.Missing(), (std::vector<long>{1, 3, 5, 7, 9, 11}));
  }
  std::ofstream(other / "rows-1-0.tsv", std::ios::binary) << "2\tpd,x\n2\tdissipative,x\n";
  EXPECT_THROW(SweepJournal::Lead(other, part, true), std::runtime_error);
  fs::remove_all(dir);
  fs::remove_all(other);
}

// The library sweep over an explicit list of points gives the rows of those points, equal to
// the whole sweep's.
TEST(SweepJournal, ExplicitPointListsGiveTheWholeSweepsRows) {
  const ScenarioDocument doc = ScenarioDocument::FromText("t_end: 6\ncontrollers: [pd, dissipative]\n", "test");
  SweepOptions o;
  o.axes = {SweepAxis::Parse("x1_0=0.5:3:3"), SweepAxis::Parse("x2_0=-2:10:4")};
  o.threads = 2;
  std::vector<std::string> all;
  RunSweep(doc, o, [&](const SweepRow& r) { all.push_back(SweepCsvLine(r)); });
  std::vector<std::string> some;
  RunSweep(doc, o, std::vector<long>{1, 4, 11}, [&](const SweepRow& r) { some.push_back(SweepCsvLine(r)); });
  ASSERT_EQ(some.size(), 6u);
  EXPECT_EQ(some[0], all[2]);
  EXPECT_EQ(some[3], all[9]);
  EXPECT_EQ(some[5], all[23]);
  EXPECT_THROW(RunSweep(doc, o, std::vector<long>{3, 2}, [](const SweepRow&) {}), std::invalid_argument);
  EXPECT_THROW(RunSweep(doc, o, std::vector<long>{12}, [](const SweepRow&) {}), std::invalid_argument);
}

}  // namespace
}  // namespace hytrack
