#include "rovar/rf/epochs.hpp"

#include <gtest/gtest.h>

#include "rovar/error.hpp"

namespace rovar::rf {
namespace {

UwbRange Range(double t_s, const std::string& anchor, const std::string& agent = "a0") {
  UwbRange r;
  r.t_ns = SecondsToNs(t_s);
  r.agent = agent;
  r.anchor = anchor;
  r.range_m = 5.0;
  return r;
}

// The simulator's pattern: anchors A0..A(n-1) ranged in turn within each 1 / 15 s epoch.
std::vector<UwbRange> SimulatorPattern(int epochs, int anchors) {
  std::vector<UwbRange> out;
  for (int e = 0; e < epochs; ++e) {
    for (int j = 0; j < anchors; ++j) {
      out.push_back(Range(e / 15.0 + j / (15.0 * anchors), "A" + std::to_string(j)));
    }
  }
  return out;
}

TEST(Epochs, GroupsTheSimulatorPatternOneEpochPerRound) {
  const std::vector<RangeEpoch> epochs = GroupEpochs(SimulatorPattern(10, 7));
  ASSERT_EQ(epochs.size(), 10u);
  for (size_t e = 0; e < epochs.size(); ++e) {
    EXPECT_EQ(epochs[e].ranges.size(), 7u);
    EXPECT_EQ(epochs[e].agent, "a0");
    EXPECT_EQ(epochs[e].t_ns, epochs[e].ranges.back().t_ns);
    EXPECT_EQ(epochs[e].ranges.front().anchor, "A0");
  }
}

TEST(Epochs, RepeatedAnchorOrLongSpanStartsANewEpoch) {
  // A0 A1 A2 A3 | A0 (a repeat once the epoch holds a fix's 4 anchors) | A1 at +0.25 s
  // (span).
  std::vector<UwbRange> ranges = {Range(0.00, "A0"), Range(0.01, "A1"), Range(0.02, "A2"),
                                  Range(0.03, "A3"), Range(0.04, "A0"), Range(0.25, "A1")};
  std::vector<RangeEpoch> epochs = GroupEpochs(ranges);
  ASSERT_EQ(epochs.size(), 3u);
  EXPECT_EQ(epochs[0].ranges.size(), 4u);
  EXPECT_EQ(epochs[0].t_ns, SecondsToNs(0.03));
  EXPECT_EQ(epochs[1].ranges.size(), 1u);
  EXPECT_EQ(epochs[2].ranges.size(), 1u);
  for (const RangeEpoch& epoch : epochs) EXPECT_TRUE(epoch.superseded.empty());
  // Three anchors listed: three make a fix.
  EpochOptions three;
  three.anchors = 3;
  ranges = {Range(0.00, "A0"), Range(0.01, "A1"), Range(0.02, "A2"), Range(0.03, "A0")};
  EXPECT_EQ(GroupEpochs(ranges, three).size(), 2u);

  // A range more than max_span_s after the epoch's first one.
  EpochOptions options;
  options.max_span_s = 0.02;
  ranges = {Range(0.00, "A0"), Range(0.01, "A1"), Range(0.02, "A2"), Range(0.021, "A3")};
  const std::vector<RangeEpoch> short_epochs = GroupEpochs(ranges, options);
  ASSERT_EQ(short_epochs.size(), 2u);
  EXPECT_EQ(short_epochs[0].ranges.size(), 3u);  // 0.02 after the first: still in
  EXPECT_EQ(short_epochs[1].ranges.size(), 1u);
  EXPECT_TRUE(GroupEpochs(std::vector<UwbRange>{}).empty());
}

// A repeat into an epoch too small for a fix supersedes the anchor's earlier range: an
// epoch keeps the latest range per anchor, the earlier ones (in time order) beside them.
TEST(Epochs, ARepeatBeforeTheEpochCanFixSupersedesTheEarlierRange) {
  const std::vector<UwbRange> ranges = {Range(0.00, "A0"), Range(0.01, "A1"), Range(0.02, "A0"),
                                        Range(0.03, "A1"), Range(0.04, "A2"), Range(0.05, "A3"),
                                        Range(0.06, "A2")};
  const std::vector<RangeEpoch> epochs = GroupEpochs(ranges);
  ASSERT_EQ(epochs.size(), 2u);
  const RangeEpoch& first = epochs[0];
  ASSERT_EQ(first.ranges.size(), 4u);
  const std::vector<std::string> order = {"A0", "A1", "A2", "A3"};
  for (size_t i = 0; i < order.size(); ++i) {
    EXPECT_EQ(first.ranges[i].anchor, order[i]);
    EXPECT_EQ(first.ranges[i].t_ns, SecondsToNs(0.02 + 0.01 * i));
  }
  ASSERT_EQ(first.superseded.size(), 2u);
  EXPECT_EQ(first.superseded[0].t_ns, 0);  // A0, superseded after A1's first range
  EXPECT_EQ(first.superseded[1].t_ns, SecondsToNs(0.01));
  EXPECT_EQ(first.FirstNs(), 0);
  EXPECT_EQ(first.t_ns, SecondsToNs(0.05));
  EXPECT_EQ(epochs[1].ranges.size(), 1u);  // A2 again, with 4 anchors in the epoch

  // The span counts from the first range, superseded or not: A0 at 0 and 0.09, A1 at
  // 0.11 is past the 0.1 s span.
  const std::vector<RangeEpoch> spanned =
      GroupEpochs({Range(0.00, "A0"), Range(0.09, "A0"), Range(0.11, "A1")});
  ASSERT_EQ(spanned.size(), 2u);
  EXPECT_EQ(spanned[0].superseded.size(), 1u);

  // One range at a time, closed by the clock as the online inputs do: the same epochs.
  EpochGrouper grouper{EpochOptions{}};
  std::vector<RangeEpoch> streamed;
  for (const UwbRange& r : ranges) {
    if (auto closed = grouper.CloseBefore(r.t_ns)) streamed.push_back(*closed);
    if (auto closed = grouper.Add(r)) streamed.push_back(*closed);
  }
  ASSERT_TRUE(grouper.open().has_value());
  EXPECT_FALSE(grouper.CloseBefore(SecondsToNs(0.06 + 0.1)).has_value());
  ASSERT_TRUE(grouper.CloseBefore(SecondsToNs(0.06 + 0.11)).has_value());
  EXPECT_FALSE(grouper.Close().has_value());
  ASSERT_EQ(streamed.size(), 1u);
  EXPECT_EQ(streamed[0].superseded.size(), 2u);
  EXPECT_EQ(streamed[0].ranges.size(), 4u);
}

// A round-robin over the anchors at a low rate (libRSF's robot: 4 anchors, 7.8 ranges a
// second): one range an epoch at the 0.1 s span, one round an epoch at the stream's own
// rate, declared (meta.yaml rates.uwb_hz) or estimated; an explicit span stays as given.
TEST(Epochs, TheSpanFollowsTheStreamsEpochRate) {
  std::vector<UwbRange> ranges;
  for (int k = 0; k < 40; ++k) ranges.push_back(Range(k / 7.8, "A" + std::to_string(k % 4)));
  EXPECT_EQ(GroupEpochs(ranges).size(), 40u);
  const EpochOptions estimated = AtStreamRate({}, 0.0, ranges);
  EXPECT_NEAR(estimated.epoch_rate_hz, 7.8 / 4, 1e-6);
  EXPECT_EQ(estimated.anchors, 4);
  EXPECT_NEAR(estimated.fix_span_s, 3.5 / 7.8, 1e-6);  // three steps back, and a half
  EXPECT_NEAR(estimated.SpanS(), 4 / 7.8, 1e-6);
  const std::vector<RangeEpoch> rounds = GroupEpochs(ranges, estimated);
  ASSERT_EQ(rounds.size(), 10u);
  for (const RangeEpoch& epoch : rounds) EXPECT_EQ(epoch.ranges.size(), 4u);
  EXPECT_NEAR(AtStreamRate({}, 2.5, ranges).SpanS(), 0.4, 1e-12);  // declared
  // Seven anchors: the span holds the four a 3-D fix needs; the simulator's 15 Hz rounds
  // keep the 0.1 s floor.
  EpochOptions seven;
  seven.epoch_rate_hz = 1.0;
  seven.anchors = 7;
  EXPECT_NEAR(seven.SpanS(), 4.0 / 7.0, 1e-12);
  EXPECT_EQ(AtStreamRate({}, 0.0, SimulatorPattern(10, 7)).SpanS(), 0.1);
  EpochOptions fixed = estimated;
  fixed.follow_rate = false;
  EXPECT_EQ(fixed.SpanS(), 0.1);
}

// A robot that hears each of 4 anchors three times in turn, 8 ranges a second: a 3-D
// fix's anchors reach 7 to 9 steps back (median 8; the span 8.5 steps), not the 3 of a
// round that ranges each anchor once (the rate's span: 4 steps). Closing an epoch on
// every repeat made 120 epochs of one anchor; now each epoch holds the latest ranges of
// the 3 anchors a planar fix takes or more, the earlier ones superseded, none lost.
TEST(Epochs, AnchorsHeardInTurnMakeEpochsWithAFixsAnchors) {
  std::vector<UwbRange> ranges;
  for (int k = 0; k < 120; ++k) ranges.push_back(Range(k / 8.0, "A" + std::to_string(k / 3 % 4)));
  const EpochOptions at_rate = AtStreamRate({}, 0.0, ranges);
  EXPECT_NEAR(at_rate.SpanS(), 8.5 / 8.0, 1e-6);
  const std::vector<RangeEpoch> epochs = GroupEpochs(ranges, at_rate);
  EXPECT_GE(epochs.size(), 15u);
  EXPECT_LE(epochs.size(), 21u);
  size_t kept = 0;
  for (size_t e = 0; e < epochs.size(); ++e) {
    if (e + 1 < epochs.size()) {
      EXPECT_GE(epochs[e].ranges.size(), 3u) << "epoch " << e;
    }
    kept += epochs[e].ranges.size() + epochs[e].superseded.size();
  }
  EXPECT_EQ(kept, ranges.size());
}

TEST(Epochs, BadStreamsAreDataErrors) {
  EXPECT_THROW(GroupEpochs({Range(0.0, "A0"), Range(0.01, "A1", "a1")}), DataError);
  EXPECT_THROW(GroupEpochs({Range(0.1, "A0"), Range(0.0, "A1")}), DataError);

  Recording rec;
  rec.anchors = {{"A0", {0, 0, 2}}, {"A1", {5, 0, 2}}};
  rec.uwb = {Range(0.0, "A0"), Range(0.01, "A1"), Range(0.0, "A0", "a1"), Range(0.01, "B9", "a1")};
  EXPECT_EQ(GroupEpochs(rec, "a0").size(), 1u);
  try {
    GroupEpochs(rec, "a1");
    FAIL() << "expected DataError";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("B9"), std::string::npos) << e.what();
  }
  EpochOptions bad;
  bad.max_span_s = 0.0;
  EXPECT_THROW(GroupEpochs(SimulatorPattern(1, 3), bad), DataError);
}

TEST(Epochs, OptionsAndParsing) {
  std::string error;
  EXPECT_TRUE(EpochOptions{}.IsValid(&error)) << error;
  EXPECT_EQ(EpochOptions{}.propagation, MotionPropagation::kConstantVelocity);
  EpochOptions o;
  o.velocity_reset_gap_s = -1.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("velocity_reset_gap_s"), std::string::npos);
  o = {};
  o.velocity_window_s = -0.1;
  EXPECT_FALSE(o.IsValid(nullptr));
  EXPECT_EQ(ParseMotionPropagation("none"), MotionPropagation::kNone);
  EXPECT_EQ(ParseMotionPropagation("constant_velocity"), MotionPropagation::kConstantVelocity);
  EXPECT_STREQ(ToString(MotionPropagation::kConstantVelocity), "constant_velocity");
  try {
    ParseMotionPropagation("spline");
    FAIL();
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("constant_velocity"), std::string::npos) << e.what();
  }
}

TEST(MotionPropagator, ConstantVelocityFromTheTwoPreviousFixes) {
  EpochOptions two_fixes;
  two_fixes.velocity_window_s = 0.0;
  MotionPropagator propagator(two_fixes);
  const RangeEpoch epoch = GroupEpochs(SimulatorPattern(3, 4))[2];  // t = 2/15 .. 2/15 + 3/60
  // No fixes yet: zero offsets.
  for (const auto& o : propagator.Offsets(epoch)) EXPECT_TRUE(o.isZero());
  EXPECT_FALSE(propagator.Velocity(epoch.t_ns));
  propagator.AddFix(SecondsToNs(0.05), {1.0, 2.0, 1.2});
  EXPECT_FALSE(propagator.Velocity(epoch.t_ns));  // one fix: no velocity
  propagator.AddFix(SecondsToNs(0.10), {1.1, 1.95, 1.3});
  const std::optional<Eigen::Vector3d> v = propagator.Velocity(epoch.t_ns);
  ASSERT_TRUE(v);
  EXPECT_NEAR(v->x(), 2.0, 1e-9);
  EXPECT_NEAR(v->y(), -1.0, 1e-9);
  EXPECT_EQ(v->z(), 0.0);  // planar
  const std::vector<Eigen::Vector3d> offsets = propagator.Offsets(epoch);
  ASSERT_EQ(offsets.size(), 4u);
  for (size_t i = 0; i < offsets.size(); ++i) {
    const double dt = NsToSeconds(epoch.ranges[i].t_ns - epoch.t_ns);
    EXPECT_NEAR(offsets[i].x(), 2.0 * dt, 1e-9);
    EXPECT_NEAR(offsets[i].y(), -1.0 * dt, 1e-9);
  }
  EXPECT_TRUE(offsets.back().isZero());  // the last range is at the epoch time
  EXPECT_LT(offsets.front().x(), 0.0);

  // A third fix: only the last two count (window 0).
  propagator.AddFix(SecondsToNs(0.20), {1.1, 1.95, 1.3});
  EXPECT_NEAR(propagator.Velocity(SecondsToNs(0.25))->norm(), 0.0, 1e-12);
}

TEST(MotionPropagator, ResetsAfterAGapAndNoneGivesZero) {
  EpochOptions two_fixes;
  two_fixes.velocity_window_s = 0.0;
  MotionPropagator propagator(two_fixes);
  propagator.AddFix(SecondsToNs(0.0), {0, 0, 0});
  propagator.AddFix(SecondsToNs(0.1), {0.1, 0, 0});
  EXPECT_TRUE(propagator.Velocity(SecondsToNs(0.5)));
  EXPECT_FALSE(propagator.Velocity(SecondsToNs(1.2)));  // > 1 s after the last fix
  propagator.AddFix(SecondsToNs(1.5), {5.0, 0, 0});     // > 1 s gap: history restarts
  EXPECT_FALSE(propagator.Velocity(SecondsToNs(1.6)));
  propagator.AddFix(SecondsToNs(1.6), {5.1, 0, 0});
  EXPECT_NEAR(propagator.Velocity(SecondsToNs(1.6))->x(), 1.0, 1e-9);
  propagator.AddFix(SecondsToNs(1.6), {9.0, 0, 0});  // same time: ignored
  EXPECT_NEAR(propagator.Velocity(SecondsToNs(1.6))->x(), 1.0, 1e-9);
  propagator.Reset();
  EXPECT_FALSE(propagator.Velocity(SecondsToNs(1.6)));

  EpochOptions none;
  none.propagation = MotionPropagation::kNone;
  MotionPropagator still(none);
  still.AddFix(SecondsToNs(0.0), {0, 0, 0});
  still.AddFix(SecondsToNs(0.1), {0.5, 0, 0});
  const RangeEpoch epoch = GroupEpochs(SimulatorPattern(2, 5))[1];
  for (const auto& o : still.Offsets(epoch)) EXPECT_TRUE(o.isZero());
}

TEST(MotionPropagator, AVelocityWindowAveragesOverOlderFixes) {
  EpochOptions options;
  options.velocity_window_s = 0.5;
  MotionPropagator propagator(options);
  // Fixes every 0.1 s on a 1 m/s line, with +-5 cm alternating noise.
  for (int i = 0; i <= 10; ++i) {
    propagator.AddFix(SecondsToNs(0.1 * i), {0.1 * i + (i % 2 ? 0.05 : -0.05), 0, 0});
  }
  // The oldest fix within 0.5 s of the last (t = 1.0, x = 0.95) is t = 0.5 (x = 0.55):
  // v = 0.4 / 0.5; the two last fixes alone would give (0.95 - 0.95) / 0.1 = 0.
  EXPECT_NEAR(propagator.Velocity(SecondsToNs(1.0))->x(), 0.8, 1e-9);
}

}  // namespace
}  // namespace rovar::rf
