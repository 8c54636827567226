// Hostile and clearly invalid recordings, table-driven: each case mutates a copy of the
// sample recording, runs one rovar command on it and expects an exit code and a message
// (never an abort, never exit 0 with a meaningless result, never raw control bytes).
// Then the output folder rules: a non-empty --out is refused without --force, --force
// clears rovar's own files only, a symlink in it is replaced, never written through.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "testing/run_rovar.hpp"
#include "testing/temp_dir.hpp"

namespace rovar {
namespace {

namespace fs = std::filesystem;
using testing::ReadFile;
using testing::RunRovar;
using testing::WriteFile;

const char kSample[] = "data/sample/home-practical-walk";

// A copy of the sample recording in `dir`.
void CopySample(const std::string& dir) {
  fs::create_directories(dir);
  for (const auto& entry : fs::directory_iterator(testing::SourcePath(kSample))) {
    fs::copy_file(entry.path(), fs::path(dir) / entry.path().filename());
  }
}

// Replaces every line of FILE (after the header) with edit(line).
void EditRows(const std::string& path, const std::function<std::string(const std::string&)>& edit) {
  const std::string text = ReadFile(path);
  std::string out;
  size_t start = 0;
  bool header = true;
  while (start < text.size()) {
    const size_t end = text.find('\n', start);
    const std::string line = text.substr(start, end - start);
    out += (header ? line : edit(line)) + "\n";
    header = false;
    if (end == std::string::npos) break;
    start = end + 1;
  }
  WriteFile(path, out);
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// The field `index` of a CSV line replaced by `value`.
std::string WithField(const std::string& line, int index, const std::string& value) {
  size_t start = 0;
  for (int i = 0; i < index; ++i) start = line.find(',', start) + 1;
  const size_t end = line.find(',', start);
  return line.substr(0, start) + value + (end == std::string::npos ? "" : line.substr(end));
}

struct Case {
  const char* name;
  std::function<void(const std::string& rec)> mutate;
  const char* command;  // {rec} and {out} are replaced
  int status;
  const char* message;
};

const std::vector<Case>& Cases() {
  static const std::vector<Case> cases = {
      {"HugeAnchorCoordinate",
       [](const std::string& rec) {
         WriteFile(rec + "/anchors.csv", ReadFile(rec + "/anchors.csv") + "H9,1e160,4.94,2.3\n");
       },
       "inspect {rec}", 1, "(x): 1e+160 outside [-1e+07, 1e+07]"},
      {"HugeTagHeight",
       [](const std::string& rec) {
         WriteFile(rec + "/meta.yaml", Replace(ReadFile(rec + "/meta.yaml"), "tag_height_m: 1.2",
                                               "tag_height_m: 1e300"));
       },
       "track --method rovar-graph --online --data {rec} --out {out}", 1, "(tag_height_m): 1e+300"},
      {"LeverArmOfAKilometre",
       [](const std::string& rec) {
         WriteFile(rec + "/meta.yaml", Replace(ReadFile(rec + "/meta.yaml"), "p_b_tag: [0, 0, 0]",
                                               "p_b_tag: [1000, 0, 0]"));
       },
       "inspect {rec}", 1, "(p_b_tag[0]): 1000 outside [-10, 10]"},
      {"HugeGroundTruth",
       [](const std::string& rec) {
         EditRows(rec + "/gt.csv", [](const std::string& l) { return WithField(l, 2, "1e200"); });
       },
       "compare --data {rec} --methods rf", 1, "gt.csv:2:3 (x): 1e+200 outside"},
      {"AllRangesZero",
       [](const std::string& rec) {
         EditRows(rec + "/uwb.csv", [](const std::string& l) { return WithField(l, 3, "0"); });
       },
       "track --method rovar-graph --data {rec} --out {out}", 1, "uwb.csv:2:4 (range): range 0"},
      {"RangeBeyondTheRadiosReach",
       [](const std::string& rec) {
         EditRows(rec + "/uwb.csv", [](const std::string& l) { return WithField(l, 3, "350"); });
       },
       "inspect {rec}", 1, "absurd range 350.000 m (> max_range_m 300.000)"},
      {"OneRangeInTenAt199m",
       [](const std::string& rec) {
         int row = 0;
         EditRows(rec + "/uwb.csv", [&row](const std::string& l) {
           return ++row % 10 == 0 ? WithField(l, 3, "199") : l;
         });
       },
       "track --method rf --data {rec} --out {out}", 0,
       "ranges (10.1 %) differ from most others of their epoch"},
      {"TwoAnchors",
       [](const std::string& rec) {
         const std::string a = ReadFile(rec + "/anchors.csv");
         WriteFile(rec + "/anchors.csv", a.substr(0, a.find("H2")));
         WriteFile(rec + "/meta.yaml",
                   Replace(ReadFile(rec + "/meta.yaml"), "nlos_anchors: [H3, H4]\n", ""));
         fs::remove(rec + "/uwb_truth.csv");
         EditRows(rec + "/uwb.csv", [](const std::string& l) {
           return l.find(",H0,") != std::string::npos || l.find(",H1,") != std::string::npos
                      ? l
                      : WithField(l, 2, l.find(",a0,") != std::string::npos ? "H0" : "H1");
         });
       },
       "track --method rf --data {rec} --out {out}", 1, "a planar position needs at least 3"},
      {"OneAnchorRanged",  // anchors.csv lists them all, the ranges name one
       [](const std::string& rec) {
         EditRows(rec + "/uwb.csv", [](const std::string& l) { return WithField(l, 2, "H0"); });
       },
       "track --method rovar-graph --data {rec} --out {out}", 1,
       "1 of the 6 anchors ranged in uwb.csv at 1 distinct position(s)"},
      {"CollinearAnchors",
       [](const std::string& rec) {
         EditRows(rec + "/anchors.csv",
                  [](const std::string& l) { return WithField(l, 2, "2.5"); });
       },
       "track --method rovar-graph --data {rec} --out {out}", 1, "lie on one line"},
      {"CoincidentAnchors",
       [](const std::string& rec) {
         EditRows(rec + "/anchors.csv",
                  [](const std::string& l) { return WithField(WithField(l, 1, "1.0"), 2, "1.0"); });
       },
       "inspect {rec}", 1, "at 1 distinct position(s)"},
      {"NamedAgentWithoutRanges",
       [](const std::string& rec) {
         WriteFile(rec + "/meta.yaml", Replace(ReadFile(rec + "/meta.yaml"), "agents: [a0, a1]",
                                               "agents: [a0, a1, a2]"));
       },
       "track --method rf --data {rec} --out {out}", 1,
       "agent 'a2' is named in meta.yaml but has no range in uwb.csv"},
      {"AgentOutsideMeta",
       [](const std::string& rec) {
         WriteFile(rec + "/meta.yaml",
                   Replace(ReadFile(rec + "/meta.yaml"), "agents: [a0, a1]", "agents: [a0]"));
       },
       "inspect {rec}", 1, "(agent): agent 'a1' is not one of meta.yaml's agents (a0)"},
      {"UnixTimeRangesWithRelativeVo",
       [](const std::string& rec) {
         EditRows(rec + "/uwb.csv", [](const std::string& l) {
           const double t = std::stod(l.substr(0, l.find(',')));
           char buffer[32];
           std::snprintf(buffer, sizeof(buffer), "%.9f", 1.7e9 + t);
           return WithField(l, 0, buffer);
         });
       },
       "inspect {rec}", 1, "no overlap (two time bases?)"},
      {"TagFiftyMetresUnderTheFloor",
       [](const std::string& rec) {
         WriteFile(rec + "/meta.yaml",
                   Replace(ReadFile(rec + "/meta.yaml"), "tag_height_m: 1.2", "tag_height_m: -50"));
       },
       "track --method rovar-graph --data {rec} --out {out}", 1, "the tag height is wrong"},
      {"TruncatedMeta",
       [](const std::string& rec) {
         const std::string meta = ReadFile(rec + "/meta.yaml");
         WriteFile(rec + "/meta.yaml", meta.substr(0, meta.find("lighting: 0.12") + 13));
       },
       "inspect {rec}", 0, "warning: meta.yaml: no final newline"},
      {"FolderIsASymlinkToItself",
       [](const std::string& rec) {
         fs::remove_all(rec);
         fs::create_directory_symlink(rec, rec);
       },
       "inspect {rec}", 1, "cannot access: Too many levels of symbolic links"},
      {"OptionalFileIsASymlinkLoop",
       [](const std::string& rec) {
         fs::remove(rec + "/vo.csv");
         fs::create_symlink(rec + "/vo.csv", rec + "/vo.csv");
       },
       "inspect {rec}", 1, "vo.csv: cannot access"},
      {"EscapeBytesInAHeader",
       [](const std::string& rec) {
         const std::string uwb = ReadFile(rec + "/uwb.csv");
         WriteFile(rec + "/uwb.csv", "t,agent,\x1b[31manchor" + uwb.substr(uwb.find(",range")));
       },
       "inspect {rec}", 1, "\\x1b[31manchor"},
      {"AFarFutureVoRowMakesNoPosesAcrossTheGap",
       [](const std::string& rec) {
         WriteFile(rec + "/vo.csv", ReadFile(rec + "/vo.csv") + "1000000,a0,0,0,0,100\n");
       },
       "track --method rovar-graph --data {rec} --out {out}", 0, "wrote 2 trajectory(ies)"},
  };
  return cases;
}

class HostileInput : public ::testing::TestWithParam<size_t> {};

TEST_P(HostileInput, GivesTheExpectedExitAndMessage) {
  const Case& c = Cases()[GetParam()];
  testing::TempDir tmp;
  const std::string rec = tmp.File("rec");
  CopySample(rec);
  c.mutate(rec);
  const std::string command = Replace(Replace(c.command, "{rec}", rec), "{out}", tmp.File("out"));
  const testing::RovarResult r = RunRovar(command);
  EXPECT_EQ(r.status, c.status) << c.name << ": " << command << "\n" << r.output;
  EXPECT_NE(r.output.find(c.message), std::string::npos) << c.name << "\n" << r.output;
  EXPECT_EQ(r.output.find('\x1b'), std::string::npos) << c.name << ": raw ESC in the output";
}

INSTANTIATE_TEST_SUITE_P(Cases,
                         HostileInput,
                         ::testing::Range<size_t>(0, Cases().size()),
                         [](const ::testing::TestParamInfo<size_t>& info) {
                           return std::string(Cases()[info.param].name);
                         });

TEST(OutputFolder, NonEmptyIsRefusedAndForceClearsOnlyRovarsOwnFiles) {
  testing::TempDir tmp;
  const std::string out = tmp.File("out");
  const std::string sample = testing::SourcePath(kSample);
  fs::create_directories(out);
  WriteFile(out + "/a9.tum", "stale\n");
  WriteFile(out + "/notes.txt", "mine\n");
  testing::RovarResult r = RunRovar("track --method vo --data " + sample + " --out " + out);
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("not empty"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--force"), std::string::npos) << r.output;

  // A link where rovar writes, pointing out of the folder: replaced, the target intact.
  WriteFile(tmp.File("victim.txt"), "precious\n");
  fs::create_symlink(tmp.File("victim.txt"), out + "/a0.tum");
  r = RunRovar("track --method vo --data " + sample + " --out " + out + " --force");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(ReadFile(tmp.File("victim.txt")), "precious\n");
  EXPECT_FALSE(fs::is_symlink(out + "/a0.tum"));
  EXPECT_FALSE(fs::exists(out + "/a9.tum")) << "a stale trajectory survived --force";
  EXPECT_EQ(ReadFile(out + "/notes.txt"), "mine\n");
  for (const auto& entry : fs::directory_iterator(out)) {
    EXPECT_EQ(entry.path().string().find(".tmp-"), std::string::npos) << entry.path();
  }

  // compare: a tracker folder that is a link out is refused, not written through.
  const std::string cmp = tmp.File("cmp");
  fs::create_directories(tmp.File("elsewhere"));
  fs::create_directories(cmp);
  fs::create_directory_symlink(tmp.File("elsewhere"), cmp + "/vo");
  r = RunRovar("compare --data " + sample + " --methods vo --out " + cmp + " --force");
  EXPECT_EQ(r.status, 0) << r.output;  // --force removed the link (rovar's folder name)
  EXPECT_TRUE(fs::is_empty(tmp.File("elsewhere")));
}

TEST(OutputFolder, SimulateOverARecordingNeedsForce) {
  testing::TempDir tmp;
  const std::string rec = tmp.File("rec");
  CopySample(rec);
  const std::string args = "simulate --env config/environments/home.yaml --seed 4 --out " + rec;
  testing::RovarResult r = RunRovar(args);
  EXPECT_EQ(r.status, 1) << r.output;
  r = RunRovar(args + " --force");
  ASSERT_EQ(r.status, 0) << r.output;
  for (const auto& entry : fs::directory_iterator(rec)) {
    EXPECT_EQ(entry.path().string().find(".tmp-"), std::string::npos) << entry.path();
  }
  r = RunRovar("inspect " + rec);
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("agents: 1 (a0)"), std::string::npos) << r.output;  // not the old 2
}

}  // namespace
}  // namespace rovar
