#include "rovar/eval/metrics.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "rovar/error.hpp"

namespace rovar::eval {
namespace {

constexpr double kDeg = M_PI / 180.0;

TrajectoryPoint Pose(double t_s, double x, double y, double z = 0.0) {
  TrajectoryPoint point;
  point.t_ns = SecondsToNs(t_s);
  point.p_w_b = Eigen::Vector3d(x, y, z);
  return point;
}

GtSample Gt(const std::string& agent,
            double t_s,
            double x,
            double y,
            std::optional<double> z = std::nullopt) {
  GtSample sample;
  sample.t_ns = SecondsToNs(t_s);
  sample.agent = agent;
  sample.x = x;
  sample.y = y;
  sample.z = z;
  return sample;
}

Trajectory Traj(const std::string& agent, std::vector<TrajectoryPoint> points) {
  Trajectory trajectory;
  trajectory.agent = agent;
  trajectory.points = std::move(points);
  return trajectory;
}

// A curvy, non-collinear GT path sampled at 10 Hz (z = 1.2 when with_z).
std::vector<GtSample> CurvyGt(bool with_z) {
  std::vector<GtSample> gt;
  for (int k = 0; k < 50; ++k) {
    const double t = 0.1 * k;
    gt.push_back(Gt("a", t, 3.0 * std::cos(0.4 * t) + 0.5 * t, 2.0 * std::sin(0.7 * t),
                    with_z ? std::optional<double>(1.2) : std::nullopt));
  }
  return gt;
}

// The GT path seen through T_est_gt (estimate = T_est_gt * gt), at the GT times.
Trajectory TransformedEstimate(const std::vector<GtSample>& gt, const Eigen::Isometry3d& T_est_gt) {
  Trajectory estimate;
  estimate.agent = "a";
  for (const GtSample& sample : gt) {
    const Eigen::Vector3d p_gt(sample.x, sample.y, sample.z.value_or(1.2));
    const Eigen::Vector3d p = T_est_gt * p_gt;
    estimate.points.push_back(Pose(NsToSeconds(sample.t_ns), p.x(), p.y(), p.z()));
  }
  return estimate;
}

Eigen::Isometry3d RotZShift(double yaw_rad, const Eigen::Vector3d& shift) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = shift;
  return T;
}

TEST(ParseAlignment, AcceptsTheThreeNamesAndListsThemOnError) {
  EXPECT_EQ(ParseAlignment("none"), Alignment::kNone);
  EXPECT_EQ(ParseAlignment("se2"), Alignment::kSe2);
  EXPECT_EQ(ParseAlignment("se3"), Alignment::kSe3);
  for (const Alignment a : {Alignment::kNone, Alignment::kSe2, Alignment::kSe3}) {
    EXPECT_EQ(ParseAlignment(AlignmentName(a)), a);
  }
  try {
    ParseAlignment("SE2");
    FAIL() << "expected DataError";
  } catch (const DataError& error) {
    const std::string what = error.what();
    EXPECT_NE(what.find("'SE2'"), std::string::npos) << what;
    EXPECT_NE(what.find("none, se2, se3"), std::string::npos) << what;
  }
}

TEST(AteOptions, IsValidRejectsNegativeOrNonFinite) {
  AteOptions options;
  std::string error;
  EXPECT_TRUE(options.IsValid(&error));
  options.max_gap_s = -0.1;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("max_gap_s"), std::string::npos);
  options.max_gap_s = 0.1;
  options.min_pair_distance_m = std::nan("");
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("min_pair_distance_m"), std::string::npos);
}

TEST(ComputeStats, EmptyGivesZeros) {
  const ErrorStats s = ComputeStats({});
  EXPECT_EQ(s.count, 0);
  EXPECT_EQ(s.median, 0.0);
  EXPECT_EQ(s.mean, 0.0);
  EXPECT_EQ(s.rmse, 0.0);
  EXPECT_EQ(s.p90, 0.0);
  EXPECT_EQ(s.max, 0.0);
}

TEST(ComputeStats, InterpolatedPercentilesLikeNumpyLinear) {
  // numpy: median([4,1,3,2]) = 2.5, percentile(.., 90) = 3.7
  const ErrorStats s = ComputeStats({4.0, 1.0, 3.0, 2.0});
  EXPECT_EQ(s.count, 4);
  EXPECT_DOUBLE_EQ(s.median, 2.5);
  EXPECT_DOUBLE_EQ(s.p90, 3.7);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.rmse, std::sqrt(30.0 / 4.0));
  EXPECT_DOUBLE_EQ(s.max, 4.0);

  const ErrorStats one = ComputeStats({0.7});
  EXPECT_EQ(one.count, 1);
  EXPECT_DOUBLE_EQ(one.median, 0.7);
  EXPECT_DOUBLE_EQ(one.p90, 0.7);
  EXPECT_DOUBLE_EQ(one.rmse, 0.7);

  EXPECT_DOUBLE_EQ(Percentile({1.0, 2.0, 3.0, 4.0, 5.0}, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(Percentile({1.0, 2.0, 3.0, 4.0, 5.0}, 100.0), 5.0);
  EXPECT_DOUBLE_EQ(Percentile({1.0, 2.0, 3.0, 4.0, 5.0}, 25.0), 2.0);
  EXPECT_DOUBLE_EQ(Percentile({0.0, 10.0}, 90.0), 9.0);
}

TEST(ComputeAte, ThreePointsWithKnownOffsets) {
  const std::vector<GtSample> gt = {Gt("a", 0.0, 0.0, 0.0), Gt("a", 1.0, 1.0, 0.0),
                                    Gt("a", 2.0, 2.0, 0.0)};
  // Offsets (0.3, 0.4) -> 0.5, (0.6, -0.8) -> 1.0, (0, 2) -> 2.0.
  const Trajectory estimate =
      Traj("a", {Pose(0.0, 0.3, 0.4), Pose(1.0, 1.6, -0.8), Pose(2.0, 2.0, 2.0)});
  const AteResult r = ComputeAte(estimate, gt);
  EXPECT_EQ(r.agent, "a");
  EXPECT_EQ(r.n_estimates, 3);
  EXPECT_EQ(r.n_associated, 3);
  ASSERT_EQ(r.errors.size(), 3u);
  EXPECT_DOUBLE_EQ(r.errors[0], 0.5);
  EXPECT_DOUBLE_EQ(r.errors[1], 1.0);
  EXPECT_DOUBLE_EQ(r.errors[2], 2.0);
  EXPECT_EQ(r.times_ns, (std::vector<int64_t>{0, kNsPerSecond, 2 * kNsPerSecond}));
  EXPECT_EQ(r.stats.count, 3);
  EXPECT_DOUBLE_EQ(r.stats.median, 1.0);
  EXPECT_DOUBLE_EQ(r.stats.mean, 3.5 / 3.0);
  EXPECT_DOUBLE_EQ(r.stats.rmse, std::sqrt(5.25 / 3.0));
  EXPECT_DOUBLE_EQ(r.stats.p90, 1.8);
  EXPECT_DOUBLE_EQ(r.stats.max, 2.0);
  EXPECT_TRUE(r.T_gt_est.isApprox(Eigen::Isometry3d::Identity()));
}

TEST(ComputeAte, InterpolatesGtBetweenSamples) {
  const std::vector<GtSample> gt = {Gt("a", 0.0, 0.0, 0.0, 1.0), Gt("a", 0.1, 1.0, 2.0, 2.0)};
  Eigen::Vector2d p;
  std::optional<double> z;
  ASSERT_TRUE(InterpolateGt(gt, SecondsToNs(0.025), 0.1, &p, &z));
  EXPECT_NEAR(p.x(), 0.25, 1e-12);
  EXPECT_NEAR(p.y(), 0.5, 1e-12);
  ASSERT_TRUE(z.has_value());
  EXPECT_NEAR(*z, 1.25, 1e-12);

  // An estimate exactly on the interpolated GT has zero error; one 0.1 m off in y, 0.1.
  const AteResult r = ComputeAte(
      Traj("a", {Pose(0.025, 0.25, 0.5), Pose(0.075, 0.75, 1.6), Pose(0.1, 1.0, 2.0)}), gt);
  ASSERT_EQ(r.n_associated, 3);
  EXPECT_NEAR(r.errors[0], 0.0, 1e-12);
  EXPECT_NEAR(r.errors[1], 0.1, 1e-12);
  EXPECT_NEAR(r.errors[2], 0.0, 1e-12);

  // z only when both bracketing samples have one.
  const std::vector<GtSample> half_z = {Gt("a", 0.0, 0.0, 0.0, 1.0), Gt("a", 0.1, 1.0, 2.0)};
  ASSERT_TRUE(InterpolateGt(half_z, SecondsToNs(0.05), 0.1, &p, &z));
  EXPECT_FALSE(z.has_value());
}

TEST(ComputeAte, RefusesGapsAndTimesOutsideTheGtSpan) {
  const std::vector<GtSample> gt = {Gt("a", 0.0, 0.0, 0.0), Gt("a", 1.0, 1.0, 0.0)};
  AteOptions options;
  options.max_gap_s = 0.25;
  const Trajectory estimate = Traj("a", {Pose(-0.01, 0.0, 0.0),    // before the span
                                         Pose(0.25, 0.25, 0.0),    // exactly at the gap
                                         Pose(0.26, 0.26, 0.0),    // beyond the gap
                                         Pose(0.5, 0.5, 0.0),      // in a long GT gap
                                         Pose(0.8, 0.8, 0.1),      // 0.2 s from GT
                                         Pose(1.0, 1.0, 0.0),      // on the last sample
                                         Pose(1.01, 1.01, 0.0)});  // after the span
  const AteResult r = ComputeAte(estimate, gt, options);
  EXPECT_EQ(r.n_estimates, 7);
  EXPECT_EQ(r.n_associated, 3);
  EXPECT_EQ(r.times_ns,
            (std::vector<int64_t>{SecondsToNs(0.25), SecondsToNs(0.8), SecondsToNs(1.0)}));
  ASSERT_EQ(r.errors.size(), 3u);
  EXPECT_NEAR(r.errors[1], 0.1, 1e-12);

  // No GT at all: nothing associated, zero stats.
  const AteResult none = ComputeAte(estimate, {}, options);
  EXPECT_EQ(none.n_associated, 0);
  EXPECT_EQ(none.stats.count, 0);
  EXPECT_EQ(none.stats.max, 0.0);
}

TEST(ComputeAte, RotatedAndShiftedEstimateNeedsAlignment) {
  const std::vector<GtSample> gt = CurvyGt(/*with_z=*/true);
  const Eigen::Isometry3d T_est_gt = RotZShift(30.0 * kDeg, Eigen::Vector3d(2.0, -1.0, 0.0));
  const Trajectory estimate = TransformedEstimate(gt, T_est_gt);

  AteOptions options;
  const AteResult raw = ComputeAte(estimate, gt, options);
  EXPECT_EQ(raw.n_associated, 50);
  EXPECT_GT(raw.stats.mean, 1.0);
  EXPECT_GT(raw.stats.max, 2.0);

  for (const Alignment alignment : {Alignment::kSe2, Alignment::kSe3}) {
    options.alignment = alignment;
    for (const bool use_z : {false, true}) {
      options.use_z = use_z;
      const AteResult aligned = ComputeAte(estimate, gt, options);
      EXPECT_EQ(aligned.n_associated, 50);
      EXPECT_LT(aligned.stats.max, 1e-9) << AlignmentName(alignment) << " use_z " << use_z;
      EXPECT_TRUE(aligned.T_gt_est.isApprox(T_est_gt.inverse(), 1e-9))
          << AlignmentName(alignment) << "\n"
          << aligned.T_gt_est.matrix();
    }
  }
  // The standalone alignment equals the one ComputeAte applied.
  options.alignment = Alignment::kSe2;
  EXPECT_TRUE(EstimateAlignment(estimate, gt, options).isApprox(T_est_gt.inverse(), 1e-9));
  const Trajectory aligned = ApplyAlignment(estimate, EstimateAlignment(estimate, gt, options));
  EXPECT_NEAR(aligned.points[7].p_w_b.x(), gt[7].x, 1e-9);
  EXPECT_NEAR(aligned.points[7].p_w_b.y(), gt[7].y, 1e-9);
}

TEST(ComputeAte, Se3AlignmentWithoutGtZIsPlanar) {
  const std::vector<GtSample> gt = CurvyGt(/*with_z=*/false);
  const Trajectory estimate =
      TransformedEstimate(gt, RotZShift(-30.0 * kDeg, Eigen::Vector3d(-4.0, 0.5, 3.0)));
  AteOptions options;
  options.alignment = Alignment::kSe3;
  options.use_z = true;  // no GT z: the error stays planar
  const AteResult r = ComputeAte(estimate, gt, options);
  EXPECT_EQ(r.n_associated, 50);
  EXPECT_LT(r.stats.max, 1e-9);
}

TEST(ComputeAte, AlignmentDoesNotScale) {
  const std::vector<GtSample> gt = CurvyGt(/*with_z=*/true);
  // Estimate = GT scaled by 2 about its centroid: the best rigid fit is the identity
  // (up to translation), leaving errors |gt_k - centroid|.
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (const GtSample& s : gt) centroid += Eigen::Vector2d(s.x, s.y);
  centroid /= static_cast<double>(gt.size());
  Trajectory estimate;
  estimate.agent = "a";
  for (const GtSample& s : gt) {
    const Eigen::Vector2d p = centroid + 2.0 * (Eigen::Vector2d(s.x, s.y) - centroid);
    estimate.points.push_back(Pose(NsToSeconds(s.t_ns), p.x(), p.y(), 1.2));
  }
  for (const Alignment alignment : {Alignment::kSe2, Alignment::kSe3}) {
    AteOptions options;
    options.alignment = alignment;
    const AteResult r = ComputeAte(estimate, gt, options);
    const Eigen::Matrix3d R = r.T_gt_est.linear();
    EXPECT_TRUE((R.transpose() * R).isApprox(Eigen::Matrix3d::Identity(), 1e-12));
    EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
    EXPECT_TRUE(R.isApprox(Eigen::Matrix3d::Identity(), 1e-9)) << R;
    ASSERT_EQ(r.errors.size(), gt.size());
    for (size_t k = 0; k < gt.size(); ++k) {
      const double expected = (Eigen::Vector2d(gt[k].x, gt[k].y) - centroid).norm();
      EXPECT_NEAR(r.errors[k], expected, 1e-9) << AlignmentName(alignment) << " k " << k;
    }
    EXPECT_GT(r.stats.mean, 0.5);
  }
}

TEST(ComputeAte, UseZTakesZFromGtWhenPresent) {
  const std::vector<GtSample> with_z = {Gt("a", 0.0, 0.0, 0.0, 1.0), Gt("a", 1.0, 1.0, 0.0, 1.0)};
  const std::vector<GtSample> no_z = {Gt("a", 0.0, 0.0, 0.0), Gt("a", 1.0, 1.0, 0.0)};
  const Trajectory estimate = Traj("a", {Pose(0.0, 0.0, 0.4, 1.3)});
  AteOptions options;
  EXPECT_NEAR(ComputeAte(estimate, with_z, options).errors.at(0), 0.4, 1e-12);
  options.use_z = true;
  EXPECT_NEAR(ComputeAte(estimate, with_z, options).errors.at(0), 0.5, 1e-12);
  EXPECT_NEAR(ComputeAte(estimate, no_z, options).errors.at(0), 0.4, 1e-12);
}

TEST(GtOfAgent, FiltersByAgentInTimeOrder) {
  Recording recording;
  recording.gt = {Gt("b", 0.2, 9.0, 9.0), Gt("a", 0.3, 3.0, 0.0), Gt("a", 0.1, 1.0, 0.0),
                  Gt("b", 0.1, 8.0, 8.0), Gt("a", 0.2, 2.0, 0.0)};
  const std::vector<GtSample> a = GtOfAgent(recording, "a");
  ASSERT_EQ(a.size(), 3u);
  EXPECT_EQ(a[0].x, 1.0);
  EXPECT_EQ(a[1].x, 2.0);
  EXPECT_EQ(a[2].x, 3.0);
  for (const GtSample& s : a) EXPECT_EQ(s.agent, "a");
  EXPECT_TRUE(GtOfAgent(recording, "c").empty());
}

// Two agents 0.1 s apart for 5 epochs; agent b's estimate at the half-epochs so it must
// be interpolated.
struct PairFixture {
  Recording recording;
  Trajectories estimates;
};

PairFixture MakePair(const Eigen::Vector2d& gt_b, const Eigen::Vector2d& est_b) {
  PairFixture f;
  Trajectory a = Traj("a", {}), b = Traj("b", {});
  for (int k = 0; k <= 4; ++k) {
    const double t = 0.1 * k;
    // Both move together along x at 1 m/s; b sits at a fixed offset from a.
    f.recording.gt.push_back(Gt("a", t, t, 0.0));
    f.recording.gt.push_back(Gt("b", t, t + gt_b.x(), gt_b.y()));
    a.points.push_back(Pose(t, t, 0.0));
  }
  for (int k = 0; k <= 5; ++k) {
    const double t = 0.1 * k - 0.05;
    b.points.push_back(Pose(t, t + est_b.x(), est_b.y()));
  }
  f.estimates["b"] = b;  // inserted first: the pair is still (a, b)
  f.estimates["a"] = a;
  return f;
}

TEST(ComputeRelativeErrors, KnownDistanceOffset) {
  const PairFixture f = MakePair({2.0, 0.0}, {2.5, 0.0});
  const std::vector<PairResult> pairs = ComputeRelativeErrors(f.estimates, f.recording);
  ASSERT_EQ(pairs.size(), 1u);
  const PairResult& p = pairs[0];
  EXPECT_EQ(p.agent_a, "a");
  EXPECT_EQ(p.agent_b, "b");
  EXPECT_EQ(p.n_epochs, 5);
  EXPECT_EQ(p.n_associated, 5);
  EXPECT_EQ(p.n_too_close, 0);
  for (const double e : p.distance_errors_m) EXPECT_NEAR(e, 0.5, 1e-9);
  for (const double e : p.angle_errors_deg) EXPECT_NEAR(e, 0.0, 1e-9);
  EXPECT_NEAR(p.distance_m.median, 0.5, 1e-9);
  EXPECT_EQ(p.angle_deg.count, 5);
}

TEST(ComputeRelativeErrors, KnownBearingError) {
  const Eigen::Vector2d est_b(2.0 * std::cos(10.0 * kDeg), 2.0 * std::sin(10.0 * kDeg));
  const PairFixture f = MakePair({2.0, 0.0}, est_b);
  const std::vector<PairResult> pairs = ComputeRelativeErrors(f.estimates, f.recording);
  ASSERT_EQ(pairs.size(), 1u);
  ASSERT_EQ(pairs[0].n_associated, 5);
  for (const double e : pairs[0].distance_errors_m) EXPECT_NEAR(e, 0.0, 1e-9);
  for (const double e : pairs[0].angle_errors_deg) EXPECT_NEAR(e, 10.0, 1e-9);
  EXPECT_NEAR(pairs[0].angle_deg.p90, 10.0, 1e-9);
}

TEST(ComputeRelativeErrors, BearingErrorWrapsAcross180) {
  // GT bearing ~ +177.14 deg, estimate ~ -177.14 deg: the error is ~5.72 deg, not ~354.
  const PairFixture f = MakePair({-2.0, 0.1}, {-2.0, -0.1});
  const std::vector<PairResult> pairs = ComputeRelativeErrors(f.estimates, f.recording);
  ASSERT_EQ(pairs.size(), 1u);
  ASSERT_EQ(pairs[0].n_associated, 5);
  const double expected = 2.0 * std::atan2(0.1, 2.0) / kDeg;
  for (const double e : pairs[0].angle_errors_deg) EXPECT_NEAR(e, expected, 1e-9);
  for (const double e : pairs[0].distance_errors_m) EXPECT_NEAR(e, 0.0, 1e-9);
}

TEST(ComputeRelativeErrors, SkipsCloseEpochsAndRefusesGaps) {
  PairFixture f = MakePair({0.2, 0.0}, {0.2, 0.0});  // GT 0.2 m apart: bearing undefined
  std::vector<PairResult> pairs = ComputeRelativeErrors(f.estimates, f.recording);
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_EQ(pairs[0].n_epochs, 5);
  EXPECT_EQ(pairs[0].n_too_close, 5);
  EXPECT_EQ(pairs[0].n_associated, 0);
  EXPECT_EQ(pairs[0].distance_m.count, 0);

  // Agent b's estimate only up to t = 0.15 s: a's epochs at 0.3 and 0.4 s are refused
  // (outside b's span), the one at 0.2 s is 0.05 s from b's last sample but past it.
  f = MakePair({2.0, 0.0}, {2.5, 0.0});
  f.estimates["b"].points.resize(3);  // t = -0.05, 0.05, 0.15
  pairs = ComputeRelativeErrors(f.estimates, f.recording);
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_EQ(pairs[0].n_associated, 2);
  EXPECT_EQ(pairs[0].times_ns, (std::vector<int64_t>{0, SecondsToNs(0.1)}));

  // A tighter gap refuses every epoch (b's samples are 0.05 s away).
  f = MakePair({2.0, 0.0}, {2.5, 0.0});
  AteOptions options;
  options.max_gap_s = 0.04;
  pairs = ComputeRelativeErrors(f.estimates, f.recording, options);
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_EQ(pairs[0].n_associated, 0);
  EXPECT_EQ(pairs[0].n_too_close, 0);
}

TEST(ComputeRelativeErrors, EveryPairInSortedOrder) {
  PairFixture f = MakePair({2.0, 0.0}, {2.0, 0.0});
  Trajectory c = Traj("c", {});
  for (int k = 0; k <= 4; ++k) {
    const double t = 0.1 * k;
    f.recording.gt.push_back(Gt("c", t, t, 3.0));
    c.points.push_back(Pose(t, t, 3.0));
  }
  f.estimates["c"] = c;
  f.estimates["d"] = Traj("d", {});  // no estimate: no pairs with d
  const std::vector<PairResult> pairs = ComputeRelativeErrors(f.estimates, f.recording);
  ASSERT_EQ(pairs.size(), 3u);
  EXPECT_EQ(pairs[0].agent_a + pairs[0].agent_b, "ab");
  EXPECT_EQ(pairs[1].agent_a + pairs[1].agent_b, "ac");
  EXPECT_EQ(pairs[2].agent_a + pairs[2].agent_b, "bc");
  // At a's 5 epochs everything is within reach; b's 6 epochs (-0.05 .. 0.45 s) reach c's
  // and the GT's span (0 .. 0.4 s) at 4 of them.
  EXPECT_EQ(pairs[0].n_associated, 5);
  EXPECT_EQ(pairs[1].n_associated, 5);
  EXPECT_EQ(pairs[2].n_epochs, 6);
  EXPECT_EQ(pairs[2].n_associated, 4);
  for (const PairResult& p : pairs) {
    EXPECT_LT(p.distance_m.max, 1e-9);
    EXPECT_LT(p.angle_deg.max, 1e-9);
  }
}

TEST(ComputeRelativeErrors, AlignsEachAgentToItsOwnGt) {
  // Each agent's estimate in its own rotated, shifted frame (as VO reports it).
  Recording recording;
  recording.gt = CurvyGt(/*with_z=*/false);
  std::vector<GtSample> gt_b = CurvyGt(/*with_z=*/false);
  for (GtSample& s : gt_b) {
    s.agent = "b";
    s.y += 3.0;
    recording.gt.push_back(s);
  }
  Trajectories estimates;
  estimates["a"] = TransformedEstimate(GtOfAgent(recording, "a"),
                                       RotZShift(30.0 * kDeg, Eigen::Vector3d(1.0, 2.0, 0.0)));
  estimates["b"] = TransformedEstimate(gt_b, RotZShift(-70.0 * kDeg, Eigen::Vector3d::Zero()));
  estimates["b"].agent = "b";
  const std::vector<PairResult> raw = ComputeRelativeErrors(estimates, recording);
  ASSERT_EQ(raw.size(), 1u);
  EXPECT_GT(raw[0].angle_deg.max, 10.0);
  AteOptions options;
  options.alignment = Alignment::kSe2;
  const std::vector<PairResult> aligned = ComputeRelativeErrors(estimates, recording, options);
  ASSERT_EQ(aligned.size(), 1u);
  EXPECT_EQ(aligned[0].n_associated, 50);
  EXPECT_LT(aligned[0].distance_m.max, 1e-9);
  EXPECT_LT(aligned[0].angle_deg.max, 1e-7);
}

}  // namespace
}  // namespace rovar::eval
