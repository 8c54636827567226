// ReadRecording / WriteRecording: the valid fixture, byte-exact round trips, and one
// test per validation rule, each asserting that the error names file, line and column.

#include <gtest/gtest.h>

#include <cmath>

#include "io/io_test_util.hpp"
#include "rovar/recording.hpp"

namespace rovar {
namespace {

using testing::FixtureCopy;
using testing::FixtureDir;
using testing::FixtureFiles;
using testing::Has;
using testing::ReadFile;
using testing::TempDir;

TEST(RecordingIo, ReadsValidFixture) {
  ReadReport report;
  const Recording rec = ReadRecording(FixtureDir(), {}, &report);
  ASSERT_EQ(rec.anchors.size(), 4u);
  EXPECT_EQ(rec.anchors[2].id, "A3");
  EXPECT_EQ(rec.anchors[2].p_w_anchor, Eigen::Vector3d(10, 8, 2));
  ASSERT_EQ(rec.uwb.size(), 6u);
  EXPECT_EQ(rec.vo.size(), 5u);
  EXPECT_EQ(rec.gt.size(), 5u);
  EXPECT_EQ(rec.imu.size(), 2u);
  EXPECT_EQ(rec.inter_agent.size(), 2u);
  EXPECT_EQ(rec.uwb_truth.size(), 3u);
  EXPECT_EQ(report.rows_read.at("uwb.csv"), 6);
  EXPECT_EQ(report.TotalSkipped(), 0);

  const UwbRange& first = rec.uwb[0];
  EXPECT_EQ(first.t_ns, 0);
  EXPECT_EQ(first.agent, "p1");
  EXPECT_EQ(first.anchor, "A1");
  EXPECT_DOUBLE_EQ(first.range_m, 2.1);
  ASSERT_TRUE(first.rx_power_dbm.has_value());
  EXPECT_TRUE(first.rx_power_derived);
  EXPECT_NEAR(*first.rx_power_dbm, -89.77308827664694, 1e-9);
  EXPECT_DOUBLE_EQ(*first.fp_power_dbm, -85.5);
  // Given rx_power is kept, not derived; empty diagnostics stay empty.
  EXPECT_FALSE(rec.uwb[2].rx_power_derived);
  EXPECT_DOUBLE_EQ(*rec.uwb[2].rx_power_dbm, -80.0);
  EXPECT_FALSE(rec.uwb[1].cir_power || rec.uwb[1].rx_power_dbm || rec.uwb[1].fp_power_dbm);
  EXPECT_EQ(rec.uwb[4].t_ns, 66'666'667);

  EXPECT_EQ(rec.vo[3].keypoints, 90);
  EXPECT_TRUE(rec.gt[0].z.has_value());
  EXPECT_FALSE(rec.gt[1].z.has_value());
  EXPECT_TRUE(rec.uwb_truth[1].nlos);
  EXPECT_EQ(rec.uwb_truth[1].walls_crossed, 1);
  EXPECT_EQ(rec.meta.agents, (std::vector<std::string>{"p1", "p2"}));
  EXPECT_EQ(rec.meta.nlos_anchors, std::vector<std::string>{"A3"});
}

TEST(RecordingIo, WithoutTruthLeavesUwbTruthUnreadAndTheRestAsIs) {
  ReadOptions options;
  options.with_truth = false;
  ReadReport report;
  const Recording rec = ReadRecording(FixtureDir(), options, &report);
  EXPECT_TRUE(rec.uwb_truth.empty());
  EXPECT_EQ(report.rows_read.count("uwb_truth.csv"), 0u);
  const Recording full = ReadRecording(FixtureDir());
  EXPECT_EQ(rec.uwb.size(), full.uwb.size());
  EXPECT_EQ(rec.gt.size(), full.gt.size());
}

TEST(RecordingIo, WriteIsCanonicalAndRoundTripsByteIdentical) {
  const Recording rec = ReadRecording(FixtureDir());
  TempDir once, twice;
  WriteRecording(rec, once.path());
  WriteRecording(ReadRecording(once.path()), twice.path());
  for (const std::string& name : FixtureFiles()) {
    // The fixture is written in canonical form, so every write reproduces it.
    EXPECT_EQ(ReadFile(once.File(name)), ReadFile(FixtureDir() + "/" + name)) << name;
    EXPECT_EQ(ReadFile(twice.File(name)), ReadFile(once.File(name))) << name;
  }
}

// Wheel odometry has no keypoints: an empty field reads as "not visual" and writes back
// empty; a bad count is still an error.
TEST(RecordingIo, AnEmptyKeypointsFieldIsOdometryThatIsNotVisual) {
  FixtureCopy folder;
  folder.ReplaceLine("vo.csv", 2, "0.000000000,p1,0.000000,0.000000,0.000000,");
  const Recording rec = ReadRecording(folder.path());
  EXPECT_FALSE(rec.vo[0].visual());
  EXPECT_EQ(rec.vo[0].keypoints, VoSample::kNotVisual);
  EXPECT_TRUE(rec.vo[1].visual());
  TempDir out;
  WriteRecording(rec, out.path());
  EXPECT_TRUE(Has(ReadFile(out.File("vo.csv")), "\n0.000000000,p1,0.000000,0.000000,0.000000,\n"));
  EXPECT_FALSE(ReadRecording(out.path()).vo[0].visual());
  folder.ReplaceLine("vo.csv", 2, "0.000000000,p1,0.000000,0.000000,0.000000,-1");
  EXPECT_TRUE(Has(folder.ReadError(), "vo.csv:2:6 (keypoints): expected a non-negative integer"));
}

// Odometry that gives heights (a drone's): vo.csv's optional z column reads, writes back
// (empty where a row has none) and is checked like every coordinate.
TEST(RecordingIo, TheOptionalZColumnOfVoIsTheOdometrysHeight) {
  FixtureCopy folder;
  const Recording plain = ReadRecording(folder.path());
  ASSERT_GE(plain.vo.size(), 2u);
  EXPECT_FALSE(plain.vo[0].z.has_value());
  // The column added, empty on every row but the first.
  std::string with_z;
  const std::vector<std::string> lines = folder.Lines("vo.csv");
  for (size_t k = 0; k < lines.size(); ++k) {
    with_z += k == 0   ? "t,agent,x,y,yaw,keypoints,z\n"
              : k == 1 ? "0.000000000,p1,0.000000,0.000000,0.000000,300,1.250000\n"
                       : lines[k] + ",\n";
  }
  folder.Set("vo.csv", with_z);
  const Recording rec = ReadRecording(folder.path());
  ASSERT_TRUE(rec.vo[0].z.has_value());
  EXPECT_EQ(*rec.vo[0].z, 1.25);
  EXPECT_FALSE(rec.vo[1].z.has_value());
  TempDir out;
  WriteRecording(rec, out.path());
  const std::string written = ReadFile(out.File("vo.csv"));
  EXPECT_TRUE(Has(written, "t,agent,x,y,yaw,keypoints,z\n"));
  EXPECT_TRUE(Has(written, "\n0.000000000,p1,0.000000,0.000000,0.000000,300,1.250000\n"));
  EXPECT_EQ(*ReadRecording(out.path()).vo[0].z, 1.25);
  folder.ReplaceLine("vo.csv", 2, "0.000000000,p1,0.000000,0.000000,0.000000,300,high");
  EXPECT_TRUE(Has(folder.ReadError(), "vo.csv:2:7 (z)"));
}

TEST(RecordingIo, WriterRemovesStaleOptionalFiles) {
  FixtureCopy folder;
  Recording rec = ReadRecording(folder.path());
  rec.vo.clear();
  rec.uwb_truth.clear();
  WriteRecording(rec, folder.path());
  EXPECT_FALSE(std::filesystem::exists(folder.File("vo.csv")));
  EXPECT_FALSE(std::filesystem::exists(folder.File("uwb_truth.csv")));
  EXPECT_TRUE(ReadRecording(folder.path()).vo.empty());
}

TEST(RecordingIo, OptionalFilesAbsentGiveEmptyStreams) {
  FixtureCopy folder;
  for (const char* name : {"vo.csv", "gt.csv", "imu.csv", "inter_agent_uwb.csv", "uwb_truth.csv"}) {
    folder.Remove(name);
  }
  ReadReport report;
  const Recording rec = ReadRecording(folder.path(), {}, &report);
  EXPECT_EQ(rec.uwb.size(), 6u);
  EXPECT_TRUE(rec.vo.empty() && rec.gt.empty() && rec.imu.empty() && rec.inter_agent.empty() &&
              rec.uwb_truth.empty());
  EXPECT_EQ(report.rows_read.count("vo.csv"), 0u);
}

TEST(RecordingIo, MissingRequiredFileThrows) {
  for (const char* name : {"anchors.csv", "uwb.csv", "meta.yaml"}) {
    FixtureCopy folder;
    folder.Remove(name);
    const std::string error = folder.ReadError();
    EXPECT_TRUE(Has(error, name));
    EXPECT_TRUE(Has(error, "missing required file"));
  }
  EXPECT_THROW(ReadRecording("/nonexistent/rovar/recording"), DataError);
  // Structural: skip_bad_rows does not turn a missing required file into a skip.
  FixtureCopy folder;
  folder.Remove("uwb.csv");
  ReadOptions skip;
  skip.skip_bad_rows = true;
  EXPECT_TRUE(Has(folder.ReadError(skip), "missing required file uwb.csv"));
}

TEST(RecordingIo, BadHeaderNamesFileLineAndExpectedHeader) {
  FixtureCopy folder;
  folder.ReplaceLine("uwb.csv", 1, "t,agent,anchor,range,cir_power,preamble_count,rx_power");
  std::string error = folder.ReadError();
  EXPECT_TRUE(Has(error, "uwb.csv:1: "));
  EXPECT_TRUE(
      Has(error, "expected 't,agent,anchor,range,cir_power,preamble_count,rx_power,fp_power'"));
  EXPECT_TRUE(Has(error, "missing column(s) fp_power"));

  folder.ReplaceLine("uwb.csv", 1, "t,agent,anchor,rng,cir_power,preamble_count,rx_power,fp_power");
  EXPECT_TRUE(Has(folder.ReadError(), "column 'rng' should be 'range'"));

  FixtureCopy extra;
  extra.ReplaceLine("vo.csv", 1, "t,agent,x,y,yaw,keypoints,score");
  error = extra.ReadError();
  EXPECT_TRUE(Has(error, "vo.csv:1: "));
  EXPECT_TRUE(Has(error, "column 'score' should be 'z'"));

  // A bad header is structural: skip_bad_rows does not help.
  ReadOptions skip;
  skip.skip_bad_rows = true;
  EXPECT_TRUE(Has(extra.ReadError(skip), "vo.csv:1: "));

  FixtureCopy empty;
  empty.Set("anchors.csv", "");
  EXPECT_TRUE(Has(empty.ReadError(), "anchors.csv:1: empty file"));
}

TEST(RecordingIo, WrongColumnCount) {
  FixtureCopy folder;
  folder.ReplaceLine("uwb.csv", 3, "0.000000000,p2,A3,5.000000,,,");
  const std::string error = folder.ReadError();
  EXPECT_TRUE(Has(error, "uwb.csv:3: expected 8 columns"));
  EXPECT_TRUE(Has(error, "got 7"));
}

TEST(RecordingIo, NonNumericField) {
  FixtureCopy folder;
  folder.ReplaceLine("uwb.csv", 2, "0.000000000,p1,A1,2.1m,12000.000,1000.000,,-85.500");
  const std::string error = folder.ReadError();
  EXPECT_TRUE(Has(error, "uwb.csv:2:4 (range): expected a number, got '2.1m'"));

  FixtureCopy time;
  time.ReplaceLine("vo.csv", 2, "0.0s,p1,0.000000,0.000000,0.000000,550");
  EXPECT_TRUE(Has(time.ReadError(), "vo.csv:2:1 (t): expected a time in seconds"));
}

TEST(RecordingIo, EmptyRequiredField) {
  FixtureCopy folder;
  folder.ReplaceLine("gt.csv", 3, "0.000000000,p2,,7.000000,");
  EXPECT_TRUE(Has(folder.ReadError(), "gt.csv:3:3 (x): empty field"));
  FixtureCopy agent;
  agent.ReplaceLine("vo.csv", 2, "0.000000000,,0.000000,0.000000,0.000000,550");
  EXPECT_TRUE(Has(agent.ReadError(), "vo.csv:2:2 (agent): expected an id"));
}

TEST(RecordingIo, NanAndInfRejected) {
  FixtureCopy nan;
  nan.ReplaceLine("uwb.csv", 2, "0.000000000,p1,A1,nan,12000.000,1000.000,,-85.500");
  EXPECT_TRUE(Has(nan.ReadError(), "uwb.csv:2:4 (range): expected a finite number, got 'nan'"));
  FixtureCopy inf;
  inf.ReplaceLine("anchors.csv", 3, "A2,inf,0.000000,2.000000");
  EXPECT_TRUE(Has(inf.ReadError(), "anchors.csv:3:2 (x): expected a finite number"));
  FixtureCopy optional_inf;
  optional_inf.ReplaceLine("uwb.csv", 2, "0.000000000,p1,A1,2.1,12000,1000,-Infinity,");
  EXPECT_TRUE(Has(optional_inf.ReadError(), "uwb.csv:2:7 (rx_power): expected a finite number"));
}

TEST(RecordingIo, NegativeAndAbsurdRanges) {
  FixtureCopy negative;
  negative.ReplaceLine("uwb.csv", 4, "0.020000000,p1,A2,-0.200000,,,,");
  EXPECT_TRUE(Has(negative.ReadError(), "uwb.csv:4:4 (range): negative range"));
  FixtureCopy zero;  // a DW1000's "no measurement"
  zero.ReplaceLine("uwb.csv", 4, "0.020000000,p1,A2,0,,,,");
  EXPECT_TRUE(Has(zero.ReadError(), "uwb.csv:4:4 (range): range 0 (no measurement"));

  FixtureCopy absurd;
  absurd.ReplaceLine("inter_agent_uwb.csv", 2, "0.050000000,p1,p2,350.000000");
  EXPECT_TRUE(Has(absurd.ReadError(), "inter_agent_uwb.csv:2:4 (range): absurd range 350.000 m"));
  ReadOptions wide;
  wide.max_range_m = 400.0;
  EXPECT_NO_THROW(ReadRecording(absurd.path(), wide));
}

TEST(RecordingIo, UnknownAnchorId) {
  FixtureCopy uwb;
  uwb.ReplaceLine("uwb.csv", 5, "0.040000000,p1,A9,10.300000,,,,");
  EXPECT_TRUE(Has(uwb.ReadError(), "uwb.csv:5:3 (anchor): unknown anchor id 'A9'"));
  FixtureCopy truth;
  truth.ReplaceLine("uwb_truth.csv", 3, "0.000000000,p2,B3,1,1,4.700000");
  EXPECT_TRUE(Has(truth.ReadError(), "uwb_truth.csv:3:3 (anchor): unknown anchor id 'B3'"));
  FixtureCopy meta;
  meta.ReplaceLine("meta.yaml", 15, "nlos_anchors: [A3, A7]");
  const std::string error = meta.ReadError();
  EXPECT_TRUE(Has(error, "meta.yaml (nlos_anchors): unknown anchor id 'A7'"));
}

TEST(RecordingIo, DuplicateAnchorId) {
  FixtureCopy folder;
  folder.ReplaceLine("anchors.csv", 4, "A1,10.000000,8.000000,2.000000");
  EXPECT_TRUE(Has(folder.ReadError(),
                  "anchors.csv:4:1 (anchor): duplicate anchor id 'A1' (first on line 2)"));
}

TEST(RecordingIo, TimeGoingBackwardsWithinAgent) {
  FixtureCopy vo;
  vo.AppendLine("vo.csv", "0.050000000,p1,0.1,0.0,0.0,540");
  EXPECT_TRUE(Has(vo.ReadError(), "vo.csv:7:1 (t): time goes backwards for agent 'p1'"));

  FixtureCopy uwb;
  uwb.AppendLine("uwb.csv", "0.090000000,p1,A2,8.0,,,,");
  EXPECT_TRUE(Has(uwb.ReadError(), "uwb.csv:8:1 (t): time goes backwards"));

  // Agents interleave freely: p2 may be behind p1 in the file.
  FixtureCopy interleaved;
  interleaved.AppendLine("uwb.csv", "0.070000000,p2,A1,8.0,,,,");
  const Recording rec = ReadRecording(interleaved.path());
  ASSERT_EQ(rec.uwb.size(), 7u);
  // ... and the reader sorts by (t, agent, anchor).
  EXPECT_EQ(rec.uwb[5].t_ns, 70'000'000);
  EXPECT_EQ(rec.uwb[6].t_ns, 100'000'000);
}

TEST(RecordingIo, DuplicateTimestamps) {
  FixtureCopy vo;
  vo.AppendLine("vo.csv", "0.066666667,p1,0.1,0.0,0.0,540");
  EXPECT_TRUE(
      Has(vo.ReadError(), "vo.csv:7:1 (t): duplicate timestamp 0.066666667 for agent 'p1'"));
  FixtureCopy gt;
  gt.AppendLine("gt.csv", "0.100000000,p2,8.8,7.0,");
  EXPECT_TRUE(Has(gt.ReadError(), "gt.csv:7:1 (t): duplicate timestamp"));
  FixtureCopy imu;
  imu.AppendLine("imu.csv", "0.005000000,p1,0,0,9.8,0,0,0");
  EXPECT_TRUE(Has(imu.ReadError(), "imu.csv:4:1 (t): duplicate timestamp"));
  FixtureCopy uwb;
  uwb.AppendLine("uwb.csv", "0.100000000,p1,A1,2.2,,,,");
  EXPECT_TRUE(Has(uwb.ReadError(),
                  "uwb.csv:8:1 (t): duplicate timestamp 0.100000000 for agent 'p1', anchor 'A1'"));
  FixtureCopy inter;
  inter.AppendLine("inter_agent_uwb.csv", "0.050000000,p1,p2,9.7");
  EXPECT_TRUE(Has(
      inter.ReadError(),
      "inter_agent_uwb.csv:4:1 (t): duplicate timestamp 0.050000000 for agent 'p1', peer 'p2'"));

  // Same time and agent but another anchor is a different measurement.
  FixtureCopy other_anchor;
  other_anchor.AppendLine("uwb.csv", "0.100000000,p1,A2,8.0,,,,");
  EXPECT_EQ(ReadRecording(other_anchor.path()).uwb.size(), 7u);
}

TEST(RecordingIo, KeypointsMustBeNonNegativeIntegers) {
  FixtureCopy negative;
  negative.ReplaceLine("vo.csv", 2, "0.000000000,p1,0.000000,0.000000,0.000000,-5");
  EXPECT_TRUE(Has(negative.ReadError(),
                  "vo.csv:2:6 (keypoints): expected a non-negative integer, got '-5'"));
  FixtureCopy fractional;
  fractional.ReplaceLine("vo.csv", 2, "0.000000000,p1,0.000000,0.000000,0.000000,550.5");
  EXPECT_TRUE(
      Has(fractional.ReadError(), "vo.csv:2:6 (keypoints): expected a non-negative integer"));
}

TEST(RecordingIo, InterAgentPeerMustDifferFromAgent) {
  FixtureCopy folder;
  folder.ReplaceLine("inter_agent_uwb.csv", 3, "0.050000000,p2,p2,9.810000");
  EXPECT_TRUE(Has(folder.ReadError(), "inter_agent_uwb.csv:3:3 (peer): peer equals agent 'p2'"));
}

TEST(RecordingIo, TimesParseExactlyAndStrictly) {
  FixtureCopy exact;
  exact.AppendLine("vo.csv", "1403715529.112143517,p1,0,0,0,500");
  EXPECT_EQ(ReadRecording(exact.path()).vo.back().t_ns, 1403715529112143517);

  FixtureCopy too_fine;
  too_fine.AppendLine("vo.csv", "1.0000000001,p1,0,0,0,500");
  EXPECT_TRUE(Has(too_fine.ReadError(), "vo.csv:7:1 (t): time has more than 9 decimals"));
  FixtureCopy negative;
  negative.ReplaceLine("imu.csv", 2, "-0.5,p1,0,0,9.8,0,0,0");
  EXPECT_TRUE(Has(negative.ReadError(), "imu.csv:2:1 (t): time must be >= 0"));
}

TEST(RecordingIo, NonPositiveCirPowerOrPreambleCount) {
  FixtureCopy c;
  c.ReplaceLine("uwb.csv", 2, "0.000000000,p1,A1,2.1,0,1000,,");
  EXPECT_TRUE(Has(c.ReadError(), "uwb.csv:2:5 (cir_power): expected a positive number"));
  FixtureCopy n;
  n.ReplaceLine("uwb.csv", 2, "0.000000000,p1,A1,2.1,12000,-3,,");
  EXPECT_TRUE(Has(n.ReadError(), "uwb.csv:2:6 (preamble_count): expected a positive number"));
}

TEST(RecordingIo, UnknownIdCharactersRejected) {
  FixtureCopy folder;
  folder.ReplaceLine("uwb.csv", 2, "0.000000000,p 1/x,A1,2.1,,,,");
  EXPECT_TRUE(Has(folder.ReadError(), "uwb.csv:2:2 (agent): expected an id"));
}

TEST(RecordingIo, CrlfAndBomAccepted) {
  FixtureCopy folder;
  for (const std::string& name : {std::string("uwb.csv"), std::string("vo.csv")}) {
    std::string text = "\xEF\xBB\xBF";
    for (const std::string& line : folder.Lines(name)) text += line + "\r\n";
    folder.Set(name, text + "\r\n");  // and a trailing empty line
  }
  const Recording crlf = ReadRecording(folder.path());
  const Recording plain = ReadRecording(FixtureDir());
  ASSERT_EQ(crlf.uwb.size(), plain.uwb.size());
  EXPECT_EQ(crlf.uwb.back().range_m, plain.uwb.back().range_m);
  EXPECT_EQ(crlf.vo.back().keypoints, plain.vo.back().keypoints);
}

TEST(RecordingIo, EmptyLineInsideFileIsAnError) {
  FixtureCopy folder;
  folder.ReplaceLine("vo.csv", 3, "");
  EXPECT_TRUE(Has(folder.ReadError(), "vo.csv:3: expected 6 columns"));
}

TEST(RecordingIo, SkipBadRowsCountsAndReports) {
  FixtureCopy folder;
  folder.ReplaceLine("uwb.csv", 3, "0.000000000,p2,A3,-5.000000,,,,");
  folder.ReplaceLine("uwb.csv", 5, "0.040000000,p1,A3,10.300000,,,");
  folder.ReplaceLine("vo.csv", 4, "0.033333333,p1,0.046000,0.000000,0.001000,lots");
  ReadOptions options;
  options.skip_bad_rows = true;
  ReadReport report;
  const Recording rec = ReadRecording(folder.path(), options, &report);
  EXPECT_EQ(rec.uwb.size(), 4u);
  EXPECT_EQ(rec.vo.size(), 4u);
  EXPECT_EQ(report.rows_skipped.at("uwb.csv"), 2);
  EXPECT_EQ(report.rows_read.at("uwb.csv"), 4);
  EXPECT_EQ(report.rows_skipped.at("vo.csv"), 1);
  EXPECT_EQ(report.rows_skipped.at("gt.csv"), 0);
  EXPECT_EQ(report.TotalSkipped(), 3);
  ASSERT_EQ(report.messages.size(), 3u);
  EXPECT_TRUE(Has(report.messages[0], "uwb.csv:3:4 (range): negative range"));
  EXPECT_TRUE(Has(report.messages[1], "uwb.csv:5: expected 8 columns"));
  EXPECT_TRUE(Has(report.messages[2], "vo.csv:4:6 (keypoints)"));

  options.max_messages = 1;
  ReadRecording(folder.path(), options, &report);
  EXPECT_EQ(report.TotalSkipped(), 3);
  EXPECT_EQ(report.messages.size(), 1u);

  // A skipped row does not advance the agent's clock.
  FixtureCopy order;
  order.ReplaceLine("vo.csv", 4, "9.0,p1,0.046000,0.000000,nan,548");
  options.max_messages = 20;
  const Recording kept = ReadRecording(order.path(), options, &report);
  EXPECT_EQ(kept.vo.size(), 4u);
  EXPECT_EQ(report.TotalSkipped(), 1);
}

TEST(RecordingIo, RxPowerFormula) {
  EXPECT_DOUBLE_EQ(RxPowerConstantA(64.0), 121.74);
  EXPECT_DOUBLE_EQ(RxPowerConstantA(16.0), 113.77);
  EXPECT_THROW(RxPowerConstantA(32.0), DataError);
  EXPECT_NEAR(RxPowerDbm(12000, 1000, 64), -89.77308827664694, 1e-9);
  EXPECT_NEAR(RxPowerDbm(9000, 980, 16), -82.87699715657985, 1e-9);
  EXPECT_THROW(RxPowerDbm(0.0, 1000, 64), DataError);
  EXPECT_THROW(RxPowerDbm(1000, -1.0, 64), DataError);
  EXPECT_TRUE(std::isfinite(RxPowerDbm(1e300, 1e-300, 64)));
}

TEST(RecordingIo, DerivedRxPowerUsesMetaPrf) {
  FixtureCopy folder;
  folder.ReplaceLine("meta.yaml", 12, "prf_mhz: 16");
  const Recording rec = ReadRecording(folder.path());
  EXPECT_NEAR(*rec.uwb[4].rx_power_dbm, -82.87699715657985, 1e-9);
  EXPECT_TRUE(rec.uwb[4].rx_power_derived);
}

TEST(RecordingIo, AgentsAndFindAnchor) {
  Recording rec = ReadRecording(FixtureDir());
  EXPECT_EQ(rec.Agents(), (std::vector<std::string>{"p1", "p2"}));
  rec.meta.agents = {"p2"};
  rec.vo.push_back({0, "zed", 0, 0, 0, 1, std::nullopt});
  rec.gt.push_back({0, "k9", 0, 0, std::nullopt});
  EXPECT_EQ(rec.Agents(), (std::vector<std::string>{"p2", "k9", "p1", "zed"}));
  ASSERT_NE(rec.FindAnchor("A4"), nullptr);
  EXPECT_EQ(rec.FindAnchor("A4")->p_w_anchor.y(), 8.0);
  EXPECT_EQ(rec.FindAnchor("A5"), nullptr);
}

TEST(RecordingIo, GtWithoutZColumn) {
  FixtureCopy folder;
  folder.Set("gt.csv", "t,agent,x,y\n0.000000000,p1,1.000000,1.000000\n");
  const Recording rec = ReadRecording(folder.path());
  ASSERT_EQ(rec.gt.size(), 1u);
  EXPECT_FALSE(rec.gt[0].z.has_value());
  TempDir out;
  WriteRecording(rec, out.path());
  EXPECT_EQ(ReadFile(out.File("gt.csv")), ReadFile(folder.File("gt.csv")));
}

}  // namespace
}  // namespace rovar
