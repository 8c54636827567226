#include "rovar/eval/report.hpp"

#include <gtest/gtest.h>

#include <map>
#include <string>
#include <vector>

#include "rovar/error.hpp"
#include "testing/temp_dir.hpp"

namespace rovar::eval {
namespace {

TrajectoryPoint Pose(int64_t t_ns, double x, double y) {
  TrajectoryPoint point;
  point.t_ns = t_ns;
  point.p_w_b = Eigen::Vector3d(x, y, 0.0);
  return point;
}

GtSample Gt(const std::string& agent, int64_t t_ns, double x, double y) {
  GtSample sample;
  sample.t_ns = t_ns;
  sample.agent = agent;
  sample.x = x;
  sample.y = y;
  return sample;
}

// GT: a at (0,0) (1,0) (2,0), b 3 m north of a, at t = 0, 1, 2 s.
// Tracker "rf": a off by 0.5, 1.0, 2.0 m, b exact. Tracker "vo": only a, exact.
struct Tiny {
  Recording recording;
  std::map<std::string, Trajectories> estimates;
};

Tiny MakeTiny() {
  Tiny tiny;
  for (int k = 0; k < 3; ++k) {
    tiny.recording.gt.push_back(Gt("a", k * kNsPerSecond, k, 0.0));
    tiny.recording.gt.push_back(Gt("b", k * kNsPerSecond, k, 3.0));
  }
  Trajectories rf;
  rf["a"].agent = "a";
  rf["a"].points = {Pose(0, 0.3, 0.4), Pose(kNsPerSecond, 1.6, -0.8),
                    Pose(2 * kNsPerSecond, 2.0, 2.0)};
  rf["b"].agent = "b";
  for (int k = 0; k < 3; ++k) rf["b"].points.push_back(Pose(k * kNsPerSecond, k, 3.0));
  Trajectories vo;
  vo["a"].agent = "a";
  for (int k = 0; k < 3; ++k) vo["a"].points.push_back(Pose(k * kNsPerSecond, k, 0.0));
  tiny.estimates["vo"] = vo;
  tiny.estimates["rf"] = rf;
  return tiny;
}

TEST(EvaluateTrackers, PerAgentAndPooledRows) {
  const Tiny tiny = MakeTiny();
  const std::vector<TrackerEvaluation> evaluations =
      EvaluateTrackers(tiny.estimates, tiny.recording);
  ASSERT_EQ(evaluations.size(), 2u);
  EXPECT_EQ(evaluations[0].tracker, "rf");
  EXPECT_EQ(evaluations[1].tracker, "vo");
  const TrackerEvaluation& rf = evaluations[0];
  ASSERT_EQ(rf.per_agent.size(), 2u);
  EXPECT_EQ(rf.all.agent, kAllAgents);
  EXPECT_EQ(rf.all.n_associated, 6);
  EXPECT_EQ(rf.all.errors.size(), 6u);
  // Pooled {0.5, 1, 2, 0, 0, 0}: sorted position 2.5 -> 0.25; 4.5 -> 1.5.
  EXPECT_DOUBLE_EQ(rf.all.stats.median, 0.25);
  EXPECT_DOUBLE_EQ(rf.all.stats.p90, 1.5);
  EXPECT_DOUBLE_EQ(rf.all.stats.mean, 3.5 / 6.0);
  ASSERT_EQ(rf.pairs.size(), 1u);
  // vo has no estimate for b: the row is there, with nothing associated, and no pair.
  const TrackerEvaluation& vo = evaluations[1];
  ASSERT_EQ(vo.per_agent.size(), 2u);
  EXPECT_EQ(vo.per_agent[1].agent, "b");
  EXPECT_EQ(vo.per_agent[1].n_estimates, 0);
  EXPECT_EQ(vo.per_agent[1].stats.count, 0);
  EXPECT_TRUE(vo.pairs.empty());
}

TEST(FormatAteTable, MatchesExpectedText) {
  const Tiny tiny = MakeTiny();
  const std::string expected =
      "ATE (m)\n"
      "tracker  agent  n  median   mean   rmse    p90    max\n"
      "-------  -----  -  ------  -----  -----  -----  -----\n"
      "rf       a      3   1.000  1.167  1.323  1.800  2.000\n"
      "rf       b      3   0.000  0.000  0.000  0.000  0.000\n"
      "rf       all    6   0.250  0.583  0.935  1.500  2.000\n"
      "vo       a      3   0.000  0.000  0.000  0.000  0.000\n"
      "vo       b      0   0.000  0.000  0.000  0.000  0.000\n"
      "vo       all    3   0.000  0.000  0.000  0.000  0.000\n";
  EXPECT_EQ(FormatAteTable(EvaluateTrackers(tiny.estimates, tiny.recording)), expected);
}

TEST(FormatAteCsv, MatchesExpectedText) {
  const Tiny tiny = MakeTiny();
  const std::string expected =
      "tracker,agent,n_estimates,n_associated,median_m,mean_m,rmse_m,p90_m,max_m,n_3d,"
      "median_3d_m,p90_3d_m\n"
      "rf,a,3,3,1.000000,1.166667,1.322876,1.800000,2.000000,0,0.000000,0.000000\n"
      "rf,b,3,3,0.000000,0.000000,0.000000,0.000000,0.000000,0,0.000000,0.000000\n"
      "rf,all,6,6,0.250000,0.583333,0.935414,1.500000,2.000000,0,0.000000,0.000000\n"
      "vo,a,3,3,0.000000,0.000000,0.000000,0.000000,0.000000,0,0.000000,0.000000\n"
      "vo,b,0,0,0.000000,0.000000,0.000000,0.000000,0.000000,0,0.000000,0.000000\n"
      "vo,all,3,3,0.000000,0.000000,0.000000,0.000000,0.000000,0,0.000000,0.000000\n";
  EXPECT_EQ(FormatAteCsv(EvaluateTrackers(tiny.estimates, tiny.recording)), expected);
}

// With GT z the table adds the 3-D median and p90 and the CSV fills n_3d.
TEST(FormatAteTable, AddsTheThreeDimensionalErrorWhereTheGtHasZ) {
  Tiny tiny = MakeTiny();
  for (GtSample& sample : tiny.recording.gt) sample.z = 1.0;  // every estimate is at z 0
  const std::vector<TrackerEvaluation> evaluations =
      EvaluateTrackers(tiny.estimates, tiny.recording);
  const AteResult& vo_a = evaluations[1].per_agent[0];
  EXPECT_EQ(vo_a.stats.median, 0.0);  // planar: exact
  EXPECT_DOUBLE_EQ(vo_a.stats_3d.median, 1.0);
  const std::string table = FormatAteTable(evaluations);
  EXPECT_NE(table.find("median_3d  p90_3d"), std::string::npos) << table;
  EXPECT_NE(table.find("vo       a      3   0.000  0.000  0.000  0.000  0.000      1.000   1.000"),
            std::string::npos)
      << table;
  EXPECT_NE(FormatAteCsv(evaluations)
                .find("vo,a,3,3,0.000000,0.000000,0.000000,0.000000,"
                      "0.000000,3,1.000000,1.000000\n"),
            std::string::npos);
}

TEST(FormatPairTable, MatchesExpectedText) {
  // rf: d_est = (-0.3, 2.6), (-0.6, 3.8), (0, 1) against (0, 3):
  // distance errors 0.38275, 0.84708, 2.0; angle errors 6.58194, 8.97263, 0 deg.
  const Tiny tiny = MakeTiny();
  const std::vector<TrackerEvaluation> evaluations =
      EvaluateTrackers(tiny.estimates, tiny.recording);
  const std::string expected_table =
      "Relative errors between agents (distance m, angle deg)\n"
      "tracker  pair  n  dist_median  dist_p90  angle_median  angle_p90\n"
      "-------  ----  -  -----------  --------  ------------  ---------\n"
      "rf       a-b   3        0.847     1.769          6.58       8.49\n";
  EXPECT_EQ(FormatPairTable(evaluations), expected_table);
  const std::string expected_csv =
      "tracker,agent_a,agent_b,n_epochs,n_associated,n_too_close,dist_median_m,dist_mean_m,"
      "dist_p90_m,dist_max_m,angle_median_deg,angle_mean_deg,angle_p90_deg,angle_max_deg\n"
      "rf,a,b,3,3,0,0.847077,1.076609,1.769415,2.000000,6.581945,5.184857,8.494490,"
      "8.972627\n";
  EXPECT_EQ(FormatPairCsv(evaluations), expected_csv);
}

TEST(FormatPoseErrorsCsv, OneRowPerAssociatedPose) {
  const Tiny tiny = MakeTiny();
  const std::string expected =
      "tracker,t,agent,error_m\n"
      "rf,0.000000000,a,0.500000\n"
      "rf,1.000000000,a,1.000000\n"
      "rf,2.000000000,a,2.000000\n"
      "rf,0.000000000,b,0.000000\n"
      "rf,1.000000000,b,0.000000\n"
      "rf,2.000000000,b,0.000000\n"
      "vo,0.000000000,a,0.000000\n"
      "vo,1.000000000,a,0.000000\n"
      "vo,2.000000000,a,0.000000\n";
  const std::vector<TrackerEvaluation> evaluations =
      EvaluateTrackers(tiny.estimates, tiny.recording);
  EXPECT_EQ(FormatPoseErrorsCsv(evaluations), expected);

  testing::TempDir dir;
  WritePoseErrorsCsv(evaluations, dir.File("errors.csv"));
  EXPECT_EQ(testing::ReadFile(dir.File("errors.csv")), expected);
  EXPECT_THROW(WritePoseErrorsCsv(evaluations, dir.File("missing/errors.csv")), DataError);
}

TEST(FormatPoseErrorsCsv, ExactSecondsAndQuotedNames) {
  Recording recording;
  recording.gt = {Gt("a,1", -1'500'000'001, 0.0, 0.0), Gt("a,1", 1'234'567'891, 0.0, 0.0)};
  std::map<std::string, Trajectories> estimates;
  Trajectory& a = estimates["x\"y"]["a,1"];
  a.agent = "a,1";
  a.points = {Pose(-1'500'000'001, 0.0, 0.25), Pose(1'234'567'891, 0.0, 0.0)};
  const std::string csv = FormatPoseErrorsCsv(EvaluateTrackers(estimates, recording));
  EXPECT_EQ(csv,
            "tracker,t,agent,error_m\n"
            "\"x\"\"y\",-1.500000001,\"a,1\",0.250000\n"
            "\"x\"\"y\",1.234567891,\"a,1\",0.000000\n");
}

}  // namespace
}  // namespace rovar::eval
