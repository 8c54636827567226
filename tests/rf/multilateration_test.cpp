#include "rovar/rf/multilateration.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <random>

namespace rovar::rf {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

// The 7 anchors of office-1 (config/environments/office-1.yaml).
std::vector<Eigen::Vector3d> OfficeAnchors() {
  return {{0.15, 5.2, 2.4},   {8.0, 12.85, 2.5}, {17.5, 4.08, 2.3}, {29.85, 8.5, 2.4},
          {22.0, 12.85, 2.4}, {6.0, 4.08, 2.4},  {2.0, 12.85, 2.2}};
}

// Anchors whose heights spread enough for a 3-D fix.
std::vector<Eigen::Vector3d> VariedHeightAnchors() {
  return {{0.0, 0.0, 2.8}, {10.0, 0.0, 0.3}, {10.0, 8.0, 2.6},
          {0.0, 8.0, 0.5}, {5.0, -1.0, 1.9}, {4.0, 9.0, 2.9}};
}

std::vector<RangeObs> ExactRanges(const std::vector<Eigen::Vector3d>& anchors,
                                  const Eigen::Vector3d& p_w_tag) {
  std::vector<RangeObs> ranges;
  for (size_t i = 0; i < anchors.size(); ++i) {
    RangeObs r;
    r.anchor = "A" + std::to_string(i);
    r.p_w_anchor = anchors[i];
    r.range_m = (p_w_tag - anchors[i]).norm();
    ranges.push_back(r);
  }
  return ranges;
}

MultilaterationOptions KnownHeight(double z) {
  MultilaterationOptions options;
  options.tag_height_m = z;
  return options;
}

TEST(Multilateration, ExactOnNoiselessRangesWithKnownHeight) {
  const Eigen::Vector3d truth(12.3, 7.4, 1.2);
  const MultilaterationResult fix =
      Multilaterate(ExactRanges(OfficeAnchors(), truth), KnownHeight(1.2));
  ASSERT_TRUE(fix.ok()) << ToString(fix.status);
  EXPECT_LT((fix.p_w_tag - truth).norm(), 1e-6);
  EXPECT_FALSE(fix.z_estimated);
  EXPECT_EQ(fix.num_ranges, 7);
  EXPECT_LT(fix.residual_rms_m, 1e-6);
  ASSERT_EQ(fix.residuals_m.size(), 7u);
  for (double r : fix.residuals_m) EXPECT_NEAR(r, 0.0, 1e-6);
  EXPECT_GT(fix.cov_xy.determinant(), 0.0);
}

TEST(Multilateration, ExactWithEveryNumberOfAnchorsFromThree) {
  const std::vector<Eigen::Vector3d> all = OfficeAnchors();
  const Eigen::Vector3d truth(9.0, 8.0, 1.2);
  for (size_t n = 3; n <= all.size(); ++n) {
    const std::vector<Eigen::Vector3d> anchors(all.begin(), all.begin() + n);
    const MultilaterationResult fix = Multilaterate(ExactRanges(anchors, truth), KnownHeight(1.2));
    ASSERT_TRUE(fix.ok()) << n << " anchors: " << ToString(fix.status);
    EXPECT_LT((fix.p_w_tag - truth).norm(), 1e-6) << n << " anchors";
  }
}

TEST(Multilateration, ExactIn3dWithAnchorsAtVariedHeights) {
  const Eigen::Vector3d truth(3.7, 5.1, 1.3);
  MultilaterationOptions options;  // height unknown, bounded to [0, 3]
  const MultilaterationResult fix =
      Multilaterate(ExactRanges(VariedHeightAnchors(), truth), options);
  ASSERT_TRUE(fix.ok()) << ToString(fix.status);
  EXPECT_TRUE(fix.z_estimated);
  EXPECT_LT((fix.p_w_tag - truth).norm(), 1e-6) << fix.p_w_tag.transpose();
  EXPECT_LT(fix.residual_rms_m, 1e-6);

  // Four ranges are enough for 3-D.
  std::vector<RangeObs> four = ExactRanges(VariedHeightAnchors(), truth);
  four.resize(4);
  const MultilaterationResult fix4 = Multilaterate(four, options);
  ASSERT_TRUE(fix4.ok());
  EXPECT_TRUE(fix4.z_estimated);
  EXPECT_LT((fix4.p_w_tag - truth).norm(), 1e-6) << fix4.p_w_tag.transpose();
}

TEST(Multilateration, UnknownHeightFallsBackTo2dAtMidBounds) {
  MultilaterationOptions options;
  options.z_min_m = 0.5;
  options.z_max_m = 1.9;  // middle 1.2 = the true height
  const Eigen::Vector3d truth(3.7, 5.1, 1.2);
  // Three ranges: too few for 3-D, a 2-D fix at mid-bounds.
  std::vector<RangeObs> three = ExactRanges(VariedHeightAnchors(), truth);
  three.resize(3);
  MultilaterationResult fix = Multilaterate(three, options);
  ASSERT_TRUE(fix.ok()) << ToString(fix.status);
  EXPECT_FALSE(fix.z_estimated);
  EXPECT_NEAR(fix.p_w_tag.z(), 1.2, 1e-12);
  EXPECT_LT((fix.p_w_tag - truth).norm(), 1e-6);
  // Anchors all at about the same height (spread 0.3 m < 0.5 m): 2-D at mid-bounds.
  fix = Multilaterate(ExactRanges(OfficeAnchors(), truth), options);
  ASSERT_TRUE(fix.ok());
  EXPECT_FALSE(fix.z_estimated);
  EXPECT_LT((fix.p_w_tag - truth).norm(), 1e-6);
}

// Sample covariance of the fixes over noisy draws against the reported covariance.
void ExpectCovarianceMatchesMonteCarlo(const std::vector<Eigen::Vector3d>& anchors,
                                       const Eigen::Vector3d& truth,
                                       const MultilaterationOptions& options,
                                       double sigma_m) {
  const MultilaterationResult exact = Multilaterate(ExactRanges(anchors, truth), options);
  ASSERT_TRUE(exact.ok());
  std::mt19937_64 rng(42);
  std::normal_distribution<double> noise(0.0, sigma_m);
  std::vector<Eigen::Vector2d> fixes;
  for (int draw = 0; draw < 2000; ++draw) {
    std::vector<RangeObs> ranges = ExactRanges(anchors, truth);
    for (RangeObs& r : ranges) {
      r.range_m += noise(rng);
      r.sigma_m = sigma_m;
    }
    const MultilaterationResult fix = Multilaterate(ranges, options);
    ASSERT_TRUE(fix.ok()) << "draw " << draw << ": " << ToString(fix.status);
    fixes.push_back(fix.p_w_tag.head<2>());
  }
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& f : fixes) mean += f;
  mean /= fixes.size();
  Eigen::Matrix2d sample = Eigen::Matrix2d::Zero();
  for (const auto& f : fixes) sample += (f - mean) * (f - mean).transpose();
  sample /= fixes.size() - 1;
  // The reported covariance scales with sigma: recompute it with sigma_m.
  std::vector<RangeObs> ranges = ExactRanges(anchors, truth);
  for (RangeObs& r : ranges) r.sigma_m = sigma_m;
  const Eigen::Matrix2d predicted = Multilaterate(ranges, options).cov_xy;
  EXPECT_NEAR(sample.trace() / predicted.trace(), 1.0, 0.2) << "sample\n"
                                                            << sample << "\npredicted\n"
                                                            << predicted;
  EXPECT_NEAR(sample(0, 0) / predicted(0, 0), 1.0, 0.2);
  EXPECT_NEAR(sample(1, 1) / predicted(1, 1), 1.0, 0.2);
  EXPECT_LT((mean - truth.head<2>()).norm(), 0.1 * std::sqrt(predicted.trace()));
}

TEST(Multilateration, CovarianceMatchesMonteCarlo2d) {
  ExpectCovarianceMatchesMonteCarlo(OfficeAnchors(), {12.3, 7.4, 1.2}, KnownHeight(1.2), 0.1);
}

TEST(Multilateration, CovarianceMatchesMonteCarloWithFewAnchors) {
  // Three anchors give an elongated error ellipse: the diagonal entries differ.
  std::vector<Eigen::Vector3d> anchors = {{0, 0, 2.5}, {12, 1, 2.5}, {3, 9, 2.5}};
  ExpectCovarianceMatchesMonteCarlo(anchors, {6.0, 2.5, 1.0}, KnownHeight(1.0), 0.05);
}

TEST(Multilateration, CovarianceMatchesMonteCarlo3d) {
  MultilaterationOptions options;
  options.z_min_m = -5.0;  // wide bounds: no clipping of the noisy z
  options.z_max_m = 8.0;
  ExpectCovarianceMatchesMonteCarlo(VariedHeightAnchors(), {3.7, 5.1, 1.3}, options, 0.05);
}

TEST(Multilateration, TwoRangesAreTooFew) {
  std::vector<RangeObs> ranges = ExactRanges(OfficeAnchors(), {5, 6, 1.2});
  ranges.resize(2);
  const MultilaterationResult fix = Multilaterate(ranges, KnownHeight(1.2));
  EXPECT_EQ(fix.status, MultilaterationStatus::kTooFewRanges);
  EXPECT_FALSE(fix.ok());
  EXPECT_EQ(fix.num_ranges, 2);
  EXPECT_STREQ(ToString(fix.status), "too_few_ranges");
  EXPECT_EQ(Multilaterate({}, KnownHeight(1.2)).status, MultilaterationStatus::kTooFewRanges);
}

TEST(Multilateration, CollinearAnchorsAreDegenerate) {
  // Anchors along a corridor wall: the fix is mirrored about the line, not unique.
  const std::vector<Eigen::Vector3d> line = {{0, 4, 2.4}, {6, 4, 2.4}, {12, 4, 2.4}, {20, 4, 2.4}};
  const Eigen::Vector3d truth(9, 5.5, 1.2);
  MultilaterationResult fix = Multilaterate(ExactRanges(line, truth), KnownHeight(1.2));
  EXPECT_EQ(fix.status, MultilaterationStatus::kDegenerateGeometry);
  EXPECT_STREQ(ToString(fix.status), "degenerate_geometry");
  // Not a wild fix: the anchors' centroid, at the tag height.
  EXPECT_NEAR(fix.p_w_tag.x(), 9.5, 1e-9);
  EXPECT_NEAR(fix.p_w_tag.y(), 4.0, 1e-9);
  EXPECT_TRUE(fix.cov_xy.isZero());
  // Nearly collinear (2 cm off a 20 m line) too.
  std::vector<Eigen::Vector3d> nearly = line;
  nearly[1].y() += 0.02;
  fix = Multilaterate(ExactRanges(nearly, truth), KnownHeight(1.2));
  EXPECT_EQ(fix.status, MultilaterationStatus::kDegenerateGeometry);
  // A 3 m offset is fine.
  nearly[1].y() += 3.0;
  fix = Multilaterate(ExactRanges(nearly, truth), KnownHeight(1.2));
  EXPECT_TRUE(fix.ok());
  EXPECT_LT((fix.p_w_tag - truth).norm(), 1e-6);
}

TEST(Multilateration, NanRangesAreIgnored) {
  const Eigen::Vector3d truth(12.3, 7.4, 1.2);
  std::vector<RangeObs> ranges = ExactRanges(OfficeAnchors(), truth);
  ranges[2].range_m = kNan;
  ranges[4].range_m = std::numeric_limits<double>::infinity();
  ranges[5].p_w_anchor.x() = kNan;
  MultilaterationResult fix = Multilaterate(ranges, KnownHeight(1.2));
  ASSERT_TRUE(fix.ok()) << ToString(fix.status);
  EXPECT_EQ(fix.num_ranges, 4);
  EXPECT_LT((fix.p_w_tag - truth).norm(), 1e-6);
  ASSERT_EQ(fix.residuals_m.size(), 7u);
  EXPECT_TRUE(std::isnan(fix.residuals_m[2]));
  EXPECT_TRUE(std::isnan(fix.residuals_m[4]));
  EXPECT_TRUE(std::isnan(fix.residuals_m[5]));
  EXPECT_NEAR(fix.residuals_m[0], 0.0, 1e-6);
  // With three ranges of which one is NaN: too few.
  ranges.resize(3);
  fix = Multilaterate(ranges, KnownHeight(1.2));
  EXPECT_EQ(fix.status, MultilaterationStatus::kTooFewRanges);
  EXPECT_EQ(fix.num_ranges, 2);
}

TEST(Multilateration, ResidualsAreRangeMinusPredicted) {
  const Eigen::Vector3d truth(12.3, 7.4, 1.2);
  std::vector<RangeObs> ranges = ExactRanges(OfficeAnchors(), truth);
  ranges[3].range_m += 1.0;  // an NLoS-like positive bias
  const MultilaterationResult fix = Multilaterate(ranges, KnownHeight(1.2));
  ASSERT_TRUE(fix.ok());
  EXPECT_GT(fix.residuals_m[3], 0.3);
  double sum_sq = 0.0;
  for (double r : fix.residuals_m) sum_sq += r * r;
  EXPECT_NEAR(fix.residual_rms_m, std::sqrt(sum_sq / 7), 1e-12);
  EXPECT_GT(fix.residual_rms_m, 0.1);
}

TEST(Multilateration, OffsetsOfAMovingTagAreHonoured) {
  // The tag walks at 1.5 m/s along +x while the 7 anchors are ranged in turn over
  // 6 / 105 s; the fix refers to the last range's time.
  const std::vector<Eigen::Vector3d> anchors = OfficeAnchors();
  const Eigen::Vector3d v(1.5, 0.4, 0.0);
  const Eigen::Vector3d p_end(12.0, 7.0, 1.2);
  const double t_end = 6.0 / 105.0;
  std::vector<RangeObs> ranges;
  for (size_t i = 0; i < anchors.size(); ++i) {
    const double t = i / 105.0;
    RangeObs r;
    r.anchor = "A" + std::to_string(i);
    r.p_w_anchor = anchors[i];
    r.offset_w = v * (t - t_end);
    r.range_m = (p_end + r.offset_w - anchors[i]).norm();
    ranges.push_back(r);
  }
  MultilaterationResult fix = Multilaterate(ranges, KnownHeight(1.2));
  ASSERT_TRUE(fix.ok());
  EXPECT_LT((fix.p_w_tag - p_end).norm(), 1e-6);
  // Without the offsets the fix lags and the residuals grow.
  for (RangeObs& r : ranges) r.offset_w.setZero();
  fix = Multilaterate(ranges, KnownHeight(1.2));
  ASSERT_TRUE(fix.ok());
  EXPECT_GT((fix.p_w_tag - p_end).norm(), 0.01);
  EXPECT_GT(fix.residual_rms_m, 0.005);
}

TEST(Multilateration, BoundsAreRespected) {
  const Eigen::Vector3d truth(12.3, 7.4, 1.2);
  MultilaterationOptions options = KnownHeight(1.2);
  options.xy_min = Eigen::Vector2d(0.0, 0.0);
  options.xy_max = Eigen::Vector2d(11.0, 20.0);  // excludes the true x
  MultilaterationResult fix = Multilaterate(ExactRanges(OfficeAnchors(), truth), options);
  ASSERT_TRUE(fix.ok()) << ToString(fix.status);
  EXPECT_LE(fix.p_w_tag.x(), 11.0 + 1e-9);
  EXPECT_NEAR(fix.p_w_tag.x(), 11.0, 1e-6);
  EXPECT_GE(fix.p_w_tag.y(), 0.0);
  // Bounds that hold the truth change nothing.
  options.xy_max = Eigen::Vector2d(30.0, 20.0);
  fix = Multilaterate(ExactRanges(OfficeAnchors(), truth), options);
  ASSERT_TRUE(fix.ok());
  EXPECT_LT((fix.p_w_tag - truth).norm(), 1e-6);

  // A 3-D fix with the true height (2.0 m) above z_max: z stays on the bound.
  MultilaterationOptions three_d;
  three_d.z_min_m = 0.0;
  three_d.z_max_m = 1.5;
  const Eigen::Vector3d high(3.7, 5.1, 2.0);
  fix = Multilaterate(ExactRanges(VariedHeightAnchors(), high), three_d);
  ASSERT_TRUE(fix.ok()) << ToString(fix.status);
  EXPECT_TRUE(fix.z_estimated);
  EXPECT_LE(fix.p_w_tag.z(), 1.5 + 1e-9);
  EXPECT_GE(fix.p_w_tag.z(), 0.0);
  EXPECT_LT((fix.p_w_tag.head<2>() - high.head<2>()).norm(), 0.5);
}

TEST(Multilateration, InitialGuessIsUsed) {
  const Eigen::Vector3d truth(12.3, 7.4, 1.2);
  const MultilaterationResult fix = Multilaterate(ExactRanges(OfficeAnchors(), truth),
                                                  KnownHeight(1.2), Eigen::Vector3d(11, 8, 0));
  ASSERT_TRUE(fix.ok());
  EXPECT_LT((fix.p_w_tag - truth).norm(), 1e-6);
  EXPECT_NEAR(fix.p_w_tag.z(), 1.2, 1e-12);
}

TEST(Multilateration, AnUnfinishedSolveIsNoConvergence) {
  MultilaterationOptions options = KnownHeight(1.2);
  options.max_iterations = 1;
  const MultilaterationResult fix = Multilaterate(ExactRanges(OfficeAnchors(), {12.3, 7.4, 1.2}),
                                                  options, Eigen::Vector3d(900, -700, 0));
  EXPECT_EQ(fix.status, MultilaterationStatus::kNoConvergence);
  EXPECT_STREQ(ToString(fix.status), "no_convergence");
  EXPECT_TRUE(fix.cov_xy.isZero());
}

TEST(Multilateration, OptionsValidity) {
  std::string error;
  MultilaterationOptions options;
  EXPECT_TRUE(options.IsValid(&error)) << error;
  auto invalid = [&](MultilaterationOptions o, const std::string& word) {
    std::string why;
    EXPECT_FALSE(o.IsValid(&why));
    EXPECT_NE(why.find(word), std::string::npos) << why;
    EXPECT_FALSE(o.IsValid(nullptr));
  };
  MultilaterationOptions o;
  o.z_min_m = 2.0;
  o.z_max_m = 1.0;
  invalid(o, "z_min_m");
  o = {};
  o.tag_height_m = kNan;
  invalid(o, "tag_height_m");
  o = {};
  o.range_sigma_m = 0.0;
  invalid(o, "range_sigma_m");
  o = {};
  o.min_geometry_ratio = 1.0;
  invalid(o, "min_geometry_ratio");
  o = {};
  o.max_iterations = 0;
  invalid(o, "max_iterations");
  o = {};
  o.xy_min = Eigen::Vector2d(0, 0);
  invalid(o, "xy_min");
  o.xy_max = Eigen::Vector2d(-1, 5);
  invalid(o, "xy_min");
  o = {};
  o.min_anchor_z_spread_m = -1.0;
  invalid(o, "min_anchor_z_spread_m");
}

// Not asserted: a quick figure for the speed target (<= 50 us per call, 7
// anchors, Release). bench/ has the Google Benchmark.
TEST(Multilateration, TimePerCallWithSevenAnchors) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 0.05);
  std::uniform_real_distribution<double> ux(1.0, 29.0), uy(4.5, 12.5), uz(0.8, 1.8);
  std::vector<Eigen::Vector3d> varied = VariedHeightAnchors();
  varied.push_back({7.0, 4.0, 1.0});  // seven anchors at varied heights
  for (const bool three_d : {false, true}) {
    std::vector<std::vector<RangeObs>> problems;
    for (int i = 0; i < 500; ++i) {
      std::vector<RangeObs> ranges =
          three_d ? ExactRanges(varied, {0.3 * ux(rng), 0.7 * uy(rng), uz(rng)})
                  : ExactRanges(OfficeAnchors(), {ux(rng), uy(rng), 1.2});
      for (RangeObs& r : ranges) r.range_m += noise(rng);
      problems.push_back(ranges);
    }
    const MultilaterationOptions options = three_d ? MultilaterationOptions{} : KnownHeight(1.2);
    std::vector<double> us;
    int ok = 0, iterations = 0;
    for (int rep = 0; rep < 4; ++rep) {
      for (const auto& ranges : problems) {
        const auto start = std::chrono::steady_clock::now();
        const MultilaterationResult fix = Multilaterate(ranges, options);
        const auto stop = std::chrono::steady_clock::now();
        us.push_back(std::chrono::duration<double, std::micro>(stop - start).count());
        ok += fix.ok() && fix.z_estimated == three_d;
        iterations += fix.iterations;
      }
    }
    std::sort(us.begin(), us.end());
    const double median = us[us.size() / 2], p90 = us[us.size() * 9 / 10];
    std::cout << "[ timing   ] Multilaterate, 7 anchors, " << (three_d ? "3-D" : "2-D")
              << ": median " << median << " us, p90 " << p90 << " us over " << us.size()
              << " calls (" << ok << " ok, " << static_cast<double>(iterations) / us.size()
              << " iterations/call)\n";
    RecordProperty(three_d ? "multilaterate_3d_median_us" : "multilaterate_2d_median_us",
                   std::to_string(median));
    EXPECT_EQ(ok, static_cast<int>(us.size()));
  }
}

}  // namespace
}  // namespace rovar::rf
