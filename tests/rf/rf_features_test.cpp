#include "rovar/rf/rf_features.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "rovar/error.hpp"

namespace rovar::rf {
namespace {

// Five anchors around a 10 x 8 m room; the tag at `p_tag`, ranged in turn at 15 Hz.
Recording RoomRecording(const Eigen::Vector3d& p_tag) {
  Recording rec;
  rec.anchors = {{"A0", {0, 0, 2.5}},
                 {"A1", {10, 0, 2.5}},
                 {"A2", {10, 8, 2.5}},
                 {"A3", {0, 8, 2.5}},
                 {"A4", {5, -0.5, 2.4}}};
  rec.meta.tag_height_m = p_tag.z();
  for (size_t j = 0; j < rec.anchors.size(); ++j) {
    UwbRange r;
    r.t_ns = SecondsToNs(1.0 + j / 75.0);
    r.agent = "a0";
    r.anchor = rec.anchors[j].id;
    r.range_m = (p_tag - rec.anchors[j].p_w_anchor).norm();
    if (j != 2) r.rx_power_dbm = -80.0 - j;
    if (j == 1) r.fp_power_dbm = -85.0;
    rec.uwb.push_back(r);
  }
  return rec;
}

MultilaterationOptions KnownHeight(double z) {
  MultilaterationOptions options;
  options.tag_height_m = z;
  return options;
}

TEST(RfFeatures, ReadingsCarryAnchorsOffsetsAndPowers) {
  const Eigen::Vector3d p_tag(3.0, 2.0, 1.2);
  const Recording rec = RoomRecording(p_tag);
  const RangeEpoch epoch = GroupEpochs(rec, "a0").at(0);
  std::vector<Eigen::Vector3d> offsets(5, Eigen::Vector3d::Zero());
  offsets[0] = {-0.1, 0.05, 0.0};
  const std::vector<AnchorReading> readings = BuildAnchorReadings(rec, epoch, offsets);
  ASSERT_EQ(readings.size(), 5u);
  EXPECT_EQ(readings[2].range.anchor, "A2");
  EXPECT_EQ(readings[2].range.p_w_anchor, Eigen::Vector3d(10, 8, 2.5));
  EXPECT_DOUBLE_EQ(readings[2].range.range_m, rec.uwb[2].range_m);
  EXPECT_EQ(readings[0].range.offset_w, offsets[0]);
  EXPECT_FALSE(readings[2].rx_power_dbm);
  EXPECT_DOUBLE_EQ(*readings[3].rx_power_dbm, -83.0);
  EXPECT_DOUBLE_EQ(*readings[1].fp_power_dbm, -85.0);
  EXPECT_FALSE(readings[0].fp_power_dbm);
  // Without offsets: zero.
  EXPECT_TRUE(BuildAnchorReadings(rec, epoch)[0].range.offset_w.isZero());

  RangeEpoch bad = epoch;
  bad.ranges[3].anchor = "Z7";
  try {
    BuildAnchorReadings(rec, bad);
    FAIL() << "expected DataError";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("Z7"), std::string::npos) << e.what();
  }
}

TEST(RfFeatures, AllAnchorsGiveTheFixAndSortedAnchorFeatures) {
  const Eigen::Vector3d p_tag(3.0, 2.0, 1.2);
  const Recording rec = RoomRecording(p_tag);
  const RangeEpoch epoch = GroupEpochs(rec, "a0").at(0);
  const std::vector<AnchorReading> readings = BuildAnchorReadings(rec, epoch);
  MultilaterationResult fix;
  const RfFeatures f = ComputeRfFeatures(epoch.t_ns, "a0", readings, SelectAllAnchors(),
                                         KnownHeight(1.2), std::nullopt, &fix);
  ASSERT_TRUE(f.ok()) << ToString(f.status);
  EXPECT_EQ(f.t_ns, epoch.t_ns);
  EXPECT_EQ(f.agent, "a0");
  EXPECT_NEAR(f.x_u, 3.0, 1e-6);
  EXPECT_NEAR(f.y_u, 2.0, 1e-6);
  EXPECT_NEAR(f.z_u, 1.2, 1e-12);
  EXPECT_FALSE(f.z_estimated);
  EXPECT_LT(f.residual_rms_m, 1e-6);
  EXPECT_GT(f.cov_xy.determinant(), 0.0);
  EXPECT_EQ(f.cov_xy, fix.cov_xy);
  EXPECT_EQ(f.num_heard, 5);
  ASSERT_EQ(f.anchors.size(), 5u);
  for (size_t i = 1; i < f.anchors.size(); ++i) {
    EXPECT_LE(f.anchors[i - 1].range_m, f.anchors[i].range_m);
  }
  EXPECT_EQ(f.anchors.front().anchor, "A4");  // (3, 2) is nearest A4 at (5, -0.5)
  for (const RfAnchorFeature& a : f.anchors) {
    EXPECT_EQ(readings[a.reading].range.anchor, a.anchor);
    if (a.anchor == "A2") {
      EXPECT_TRUE(std::isnan(a.rx_power_dbm));
    } else {
      EXPECT_FALSE(std::isnan(a.rx_power_dbm));
    }
    EXPECT_EQ(std::isnan(a.fp_power_dbm), a.anchor != "A1");
  }
  // An empty selection function means all anchors, too.
  const RfFeatures g =
      ComputeRfFeatures(epoch.t_ns, "a0", readings, AnchorSelectionFn{}, KnownHeight(1.2));
  EXPECT_EQ(g.anchors.size(), 5u);
  EXPECT_NEAR(g.x_u, f.x_u, 1e-12);
}

TEST(RfFeatures, ASelectionOfKAnchors) {
  const Recording rec = RoomRecording({3.0, 2.0, 1.2});
  const RangeEpoch epoch = GroupEpochs(rec, "a0").at(0);
  const std::vector<AnchorReading> readings = BuildAnchorReadings(rec, epoch);
  const AnchorSelectionFn pick = [](const std::vector<AnchorReading>&) {
    return std::vector<int>{3, 1, 2};
  };
  const RfFeatures f = ComputeRfFeatures(epoch.t_ns, "a0", readings, pick, KnownHeight(1.2));
  ASSERT_TRUE(f.ok());
  ASSERT_EQ(f.anchors.size(), 3u);
  EXPECT_EQ(f.num_heard, 5);
  std::vector<std::string> ids;
  for (const auto& a : f.anchors) ids.push_back(a.anchor);
  std::sort(ids.begin(), ids.end());
  EXPECT_EQ(ids, (std::vector<std::string>{"A1", "A2", "A3"}));
  EXPECT_NEAR(f.x_u, 3.0, 1e-6);

  // Two selected: too few, no covariance.
  const AnchorSelectionFn two = [](const std::vector<AnchorReading>&) {
    return std::vector<int>{0, 4};
  };
  const RfFeatures g = ComputeRfFeatures(epoch.t_ns, "a0", readings, two, KnownHeight(1.2));
  EXPECT_EQ(g.status, MultilaterationStatus::kTooFewRanges);
  EXPECT_TRUE(g.cov_xy.isZero());
  EXPECT_EQ(g.anchors.size(), 2u);
}

TEST(RfFeaturesDeathTest, ABadSelectionIsAProgrammerError) {
  const Recording rec = RoomRecording({3.0, 2.0, 1.2});
  const std::vector<AnchorReading> readings =
      BuildAnchorReadings(rec, GroupEpochs(rec, "a0").at(0));
  const AnchorSelectionFn twice = [](const std::vector<AnchorReading>&) {
    return std::vector<int>{0, 1, 1};
  };
  const AnchorSelectionFn out_of_range = [](const std::vector<AnchorReading>&) {
    return std::vector<int>{0, 1, 9};
  };
  EXPECT_DEATH(ComputeRfFeatures(0, "a0", readings, twice, KnownHeight(1.2)), "twice");
  EXPECT_DEATH(ComputeRfFeatures(0, "a0", readings, out_of_range, KnownHeight(1.2)), "index 9");
}

TEST(RfFeatures, OracleSelectionAvoidsTheBiasedAnchor) {
  const Eigen::Vector3d p_tag(3.0, 2.0, 1.2);
  Recording rec = RoomRecording(p_tag);
  rec.uwb[2].range_m += 1.5;  // A2 in NLoS
  const std::vector<AnchorReading> readings =
      BuildAnchorReadings(rec, GroupEpochs(rec, "a0").at(0));
  for (int k : {3, 4}) {
    const std::vector<int> best = SelectBestKByGt(p_tag.head<2>(), k, KnownHeight(1.2))(readings);
    ASSERT_EQ(static_cast<int>(best.size()), k);
    EXPECT_EQ(std::count(best.begin(), best.end(), 2), 0) << "k = " << k;
    const RfFeatures f = ComputeRfFeatures(
        0, "a0", readings, SelectBestKByGt(p_tag.head<2>(), k, KnownHeight(1.2)), KnownHeight(1.2));
    ASSERT_TRUE(f.ok());
    EXPECT_NEAR(f.x_u, 3.0, 1e-6);
    EXPECT_NEAR(f.y_u, 2.0, 1e-6);
  }
  // All anchors: the bias pulls the fix away.
  const RfFeatures all = ComputeRfFeatures(0, "a0", readings, SelectAllAnchors(), KnownHeight(1.2));
  EXPECT_GT(std::hypot(all.x_u - 3.0, all.y_u - 2.0), 0.1);
  // k at least the number heard: all of them.
  EXPECT_EQ(SelectBestKByGt(p_tag.head<2>(), 5, KnownHeight(1.2))(readings).size(), 5u);
  EXPECT_EQ(SelectBestKByGt(p_tag.head<2>(), 7, KnownHeight(1.2))(readings).size(), 5u);
}

std::vector<AnchorReading> RoomReadings(const Recording& rec) {
  std::vector<AnchorReading> readings;
  for (const UwbRange& r : rec.uwb) {
    AnchorReading reading;
    reading.range.anchor = r.anchor;
    reading.range.p_w_anchor = rec.FindAnchor(r.anchor)->p_w_anchor;
    reading.range.range_m = r.range_m;
    readings.push_back(reading);
  }
  return readings;
}

TEST(AnnotateReadings, NoiselessRangesFitExactlyAndLeveragesSumToTheUnknowns) {
  const Eigen::Vector3d p_tag(3.0, 5.0, 1.1);
  std::vector<AnchorReading> readings = RoomReadings(RoomRecording(p_tag));
  const MultilaterationResult fix = AnnotateReadings(&readings, KnownHeight(1.1));
  ASSERT_TRUE(fix.ok());
  EXPECT_NEAR((fix.p_w_tag - p_tag).norm(), 0.0, 1e-6);
  double leverage_sum = 0.0;
  for (const AnchorReading& r : readings) {
    EXPECT_TRUE(r.annotated);
    ASSERT_TRUE(r.fit_residual_m && r.loo_residual_m && r.leverage);
    EXPECT_NEAR(*r.fit_residual_m, 0.0, 1e-6);
    EXPECT_NEAR(*r.loo_residual_m, 0.0, 1e-6);
    EXPECT_GE(*r.leverage, 0.0);
    EXPECT_LE(*r.leverage, 1.0);
    EXPECT_FALSE(r.walls_predicted) << "no map given";
    leverage_sum += *r.leverage;
  }
  // The trace of the hat matrix is the number of unknowns: x and y at a known height.
  EXPECT_NEAR(leverage_sum, 2.0, 1e-9);
}

TEST(AnnotateReadings, TheLeaveOneOutResidualPointsAtTheBiasedRange) {
  const Eigen::Vector3d p_tag(6.0, 3.0, 1.1);
  Recording rec = RoomRecording(p_tag);
  rec.uwb[2].range_m += 1.5;  // A2 behind a wall
  std::vector<AnchorReading> readings = RoomReadings(rec);
  ASSERT_TRUE(AnnotateReadings(&readings, KnownHeight(1.1)).ok());
  int worst = -1;
  double worst_loo = 0.0;
  for (int i = 0; i < static_cast<int>(readings.size()); ++i) {
    ASSERT_TRUE(readings[i].loo_residual_m);
    // The PRESS residual is the fit residual scaled up by 1 / (1 - leverage).
    EXPECT_GE(std::abs(*readings[i].loo_residual_m), std::abs(*readings[i].fit_residual_m) - 1e-12);
    if (std::abs(*readings[i].loo_residual_m) > worst_loo) {
      worst_loo = std::abs(*readings[i].loo_residual_m);
      worst = i;
    }
  }
  EXPECT_EQ(worst, 2);
  EXPECT_GT(*readings[2].loo_residual_m, 0.5) << "a positive bias reads as a long range";
}

TEST(AnnotateReadings, AFailedFixLeavesTheFeaturesUnset) {
  std::vector<AnchorReading> readings = RoomReadings(RoomRecording({3.0, 5.0, 1.1}));
  readings.resize(2);
  readings[0].fit_residual_m = 9.0;  // stale values are cleared
  const MultilaterationResult fix = AnnotateReadings(&readings, KnownHeight(1.1));
  EXPECT_EQ(fix.status, MultilaterationStatus::kTooFewRanges);
  for (const AnchorReading& r : readings) {
    EXPECT_TRUE(r.annotated);
    EXPECT_FALSE(r.fit_residual_m || r.loo_residual_m || r.leverage || r.walls_predicted);
  }
}

}  // namespace
}  // namespace rovar::rf
