// Summarize / FormatSummary on a hand-made recording whose figures are worked out by
// hand in the comments.

#include "rovar/io/inspect.hpp"

#include <gtest/gtest.h>

#include "io/io_test_util.hpp"

namespace rovar::io {
namespace {

using rovar::testing::FixtureDir;
using rovar::testing::Has;

constexpr int64_t kS = 1'000'000'000;

UwbRange Range(int64_t t_ns, const std::string& agent, const std::string& anchor, double range_m) {
  UwbRange r;
  r.t_ns = t_ns;
  r.agent = agent;
  r.anchor = anchor;
  r.range_m = range_m;
  return r;
}

// Anchors A (0,0,0) and B (10,0,0). Agent p1 walks from (0,0) at t=0 to (10,0) at
// t=10 s (GT without z; meta.tag_height_m = 0), so |p_tag - A| = t and |p_tag - B| = 10 - t.
// Range errors: A at t=1..4: 0.1 0.2 0.3 1.0; B at t=5, 6: 0.5 0.5; a range at t=11 is
// outside the GT span. Truth: t=4 (A) and t=5 (B) NLoS, t=1,2,3 (A) and t=6 (B) LoS.
// Agent p2 has one range and VO but no GT.
Recording HandMade() {
  Recording rec;
  rec.anchors = {{"A", {0, 0, 0}}, {"B", {10, 0, 0}}};
  rec.meta.tag_height_m = 0.0;
  rec.meta.agents = {"p1", "p2"};
  rec.gt = {{0, "p1", 0, 0, std::nullopt}, {10 * kS, "p1", 10, 0, std::nullopt}};
  const std::tuple<int, const char*, double> ranges[] = {
      {1, "A", 1.1}, {2, "A", 2.2}, {3, "A", 3.3}, {4, "A", 5.0},
      {5, "B", 5.5}, {6, "B", 4.5}, {11, "A", 9.0}};
  for (const auto& [t, anchor, range] : ranges) {
    rec.uwb.push_back(Range(t * kS, "p1", anchor, range));
    if (t <= 6) rec.uwb_truth.push_back({t * kS, "p1", anchor, t == 4 || t == 5, 0, 0.0});
  }
  rec.uwb.push_back(Range(1 * kS, "p2", "B", 3.0));
  // p1 VO every 0.1 s from 0 to 10 s; keypoints 50 (lost) at 2.0-2.6 s (span 0.6 s),
  // 5.0-5.3 s (0.3 s, too short) and 9.5-10.0 s (0.5 s, at the end), else 500.
  for (int i = 0; i <= 100; ++i) {
    const bool lost = (i >= 20 && i <= 26) || (i >= 50 && i <= 53) || i >= 95;
    rec.vo.push_back({i * kS / 10, "p1", 0.0, 0.0, 0.0, lost ? 50 : 500, std::nullopt});
  }
  rec.vo.push_back({2 * kS, "p2", 0.0, 0.0, 0.0, 300, std::nullopt});
  rec.vo.push_back({4 * kS, "p2", 0.0, 0.0, 0.0, 200, std::nullopt});
  return rec;
}

TEST(Inspect, HandMadeRecording) {
  const RecordingSummary s = Summarize(HandMade());
  ASSERT_EQ(s.agents.size(), 2u);
  const AgentSummary& p1 = s.agents[0];
  EXPECT_EQ(p1.agent, "p1");
  EXPECT_EQ(p1.t_first_ns, 0);
  EXPECT_EQ(p1.t_last_ns, 11 * kS);
  EXPECT_DOUBLE_EQ(p1.duration_s, 11.0);
  EXPECT_EQ(p1.uwb.samples, 7);
  EXPECT_DOUBLE_EQ(p1.uwb.rate_hz, 7.0 / 11.0);
  EXPECT_EQ(p1.uwb_anchors, 2);
  EXPECT_DOUBLE_EQ(p1.uwb_epoch_rate_hz, 3.5 / 11.0);
  EXPECT_EQ(p1.vo.samples, 101);
  EXPECT_DOUBLE_EQ(p1.vo.rate_hz, 101.0 / 11.0);
  EXPECT_EQ(p1.gt.samples, 2);
  EXPECT_EQ(p1.imu.samples, 0);
  EXPECT_DOUBLE_EQ(*p1.median_keypoints, 500.0);
  EXPECT_EQ(p1.tracking_loss_stretches, 2);

  const AgentSummary& p2 = s.agents[1];
  EXPECT_EQ(p2.t_first_ns, 1 * kS);
  EXPECT_DOUBLE_EQ(p2.duration_s, 3.0);
  EXPECT_DOUBLE_EQ(*p2.median_keypoints, 250.0);
  EXPECT_EQ(p2.tracking_loss_stretches, 0);

  ASSERT_EQ(s.anchors.size(), 2u);
  EXPECT_EQ(s.anchors[0].ranges, 5);
  EXPECT_EQ(s.anchors[1].ranges, 3);
  EXPECT_DOUBLE_EQ(*s.anchors[0].nlos_share, 0.25);
  EXPECT_DOUBLE_EQ(*s.anchors[1].nlos_share, 0.5);
  EXPECT_EQ(s.anchors[0].range_error.count, 4);
  EXPECT_NEAR(s.anchors[0].range_error.median, 0.25, 1e-12);

  EXPECT_EQ(s.uwb_ranges, 8);
  EXPECT_TRUE(s.has_truth);
  EXPECT_EQ(s.truth_matched, 6);
  EXPECT_DOUBLE_EQ(*s.nlos_share, 2.0 / 6.0);

  EXPECT_TRUE(s.has_range_error);
  EXPECT_EQ(s.ranges_outside_gt, 2);  // p1 at t=11, p2 (no GT)
  // All: 0.1 0.2 0.3 0.5 0.5 1.0 -> median 0.4, mean 2.6/6, p90 at index 4.5 -> 0.75.
  EXPECT_EQ(s.range_error.count, 6);
  EXPECT_NEAR(s.range_error.median, 0.4, 1e-12);
  EXPECT_NEAR(s.range_error.mean, 2.6 / 6.0, 1e-12);
  EXPECT_NEAR(s.range_error.p90, 0.75, 1e-12);
  // LoS: 0.1 0.2 0.3 0.5; NLoS: 1.0 0.5.
  EXPECT_EQ(s.range_error_los.count, 4);
  EXPECT_NEAR(s.range_error_los.median, 0.25, 1e-12);
  EXPECT_NEAR(s.range_error_los.mean, 0.275, 1e-12);
  EXPECT_NEAR(s.range_error_los.p90, 0.44, 1e-12);  // index 2.7: 0.3 + 0.7 * 0.2
  EXPECT_EQ(s.range_error_nlos.count, 2);
  EXPECT_NEAR(s.range_error_nlos.median, 0.75, 1e-12);
  EXPECT_DOUBLE_EQ(*s.median_keypoints, 500.0);

  const std::string text = FormatSummary(s);
  EXPECT_TRUE(Has(text, "agents: 2 (p1, p2)\n"));
  EXPECT_TRUE(Has(text, "agent p1: duration 11.000 s (0.000000000 .. 11.000000000)"));
  EXPECT_TRUE(Has(text, "2 anchors, epochs 0.318 Hz"));
  EXPECT_TRUE(Has(text, "tracking-loss stretches 2"));
  EXPECT_TRUE(Has(text, "nlos  25.0%"));
  EXPECT_TRUE(Has(text, "uwb ranges: 8, nlos 33.3% of 6 with truth"));
  EXPECT_TRUE(Has(text, "n=6 median 0.400 mean 0.433 p90 0.750"));
  EXPECT_TRUE(Has(text, "NLoS: n=2 median 0.750"));
  EXPECT_TRUE(Has(text, "note: 2 ranges outside their agent's GT time span skipped"));
  EXPECT_EQ(text, FormatSummary(Summarize(HandMade())));  // deterministic
}

TEST(Inspect, GtZIsUsedWhenPresent) {
  Recording rec;
  rec.anchors = {{"A", {0, 0, 0}}};
  rec.gt = {{0, "a", 3, 0, 4.0}, {2 * kS, "a", 3, 0, 4.0}};
  rec.uwb.push_back(Range(kS, "a", "A", 5.2));
  const RecordingSummary s = Summarize(rec);
  ASSERT_EQ(s.range_error.count, 1);
  EXPECT_NEAR(s.range_error.median, 0.2, 1e-12);  // |(3, 0, 4)| = 5
  EXPECT_FALSE(s.has_truth);
  EXPECT_FALSE(s.nlos_share.has_value());
  EXPECT_TRUE(Has(FormatSummary(s), "note: no uwb_truth.csv"));
}

TEST(Inspect, WithoutHeightOrGtTheErrorIsSkippedWithANote) {
  Recording rec;
  rec.anchors = {{"A", {0, 0, 0}}};
  rec.gt = {{0, "a", 3, 0, std::nullopt}, {2 * kS, "a", 3, 0, std::nullopt}};
  rec.uwb.push_back(Range(kS, "a", "A", 5.2));
  RecordingSummary s = Summarize(rec);
  EXPECT_FALSE(s.has_range_error);
  EXPECT_TRUE(Has(FormatSummary(s), "1 ranges skipped: GT has no z and meta.yaml no tag_height_m"));
  rec.gt.clear();
  s = Summarize(rec);
  EXPECT_FALSE(s.has_range_error);
  EXPECT_TRUE(Has(FormatSummary(s), "no gt.csv"));
}

TEST(Inspect, FixtureAndEmptyRecording) {
  const RecordingSummary s = Summarize(ReadRecording(FixtureDir()));
  ASSERT_EQ(s.agents.size(), 2u);
  EXPECT_DOUBLE_EQ(s.agents[0].duration_s, 0.1);
  EXPECT_EQ(s.truth_matched, 3);
  EXPECT_GT(s.range_error.count, 0);
  EXPECT_FALSE(FormatSummary(s).empty());

  const RecordingSummary empty = Summarize(Recording{});
  EXPECT_TRUE(empty.agents.empty());
  EXPECT_TRUE(Has(FormatSummary(empty), "agents: 0\n"));

  SummaryOptions bad;
  bad.loss_min_s = -1.0;
  std::string error;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_THROW(Summarize(Recording{}, bad), DataError);
}

}  // namespace
}  // namespace rovar::io
